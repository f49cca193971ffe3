"""Schema of the a priori knowledge base (SQLite), shared by sweeps (writers) and PRISM (reader).

One row per case. Peaks are over the whole manoeuvre; percentages are of the control range
((value - min) / (max - min) * 100, so 100 % is the upper limit, 0 % the lower one).
"""

CONTROLS = ("theta0", "theta1s", "theta1c", "theta0tr")

COLUMNS = (
    ("case_id", "TEXT PRIMARY KEY"),  # stable hash of the case parameters
    ("sweep_id", "TEXT"),
    ("aircraft", "TEXT NOT NULL"),
    ("type", "TEXT NOT NULL"),  # manoeuvre type: pop-up, lateral-realignment, ...
    ("method", "TEXT NOT NULL"),  # inverse | prism
    ("speed_kt", "REAL"),
    ("height_m", "REAL"),
    ("offset_m", "REAL"),
    ("distance_m", "REAL"),
    ("duration_s", "REAL"),
    ("constraint_", "TEXT"),  # heading | sideslip
    ("horizon_s", "REAL"),
    ("status", "TEXT NOT NULL"),  # converged, limit-breached, diverged, completed, completed-modified, aborted, error
    ("reason", "TEXT"),
) + tuple(
    col
    for c in CONTROLS
    for col in (
        (f"min_{c}_deg", "REAL"),
        (f"max_{c}_deg", "REAL"),
        (f"min_{c}_pct", "REAL"),
        (f"max_{c}_pct", "REAL"),
        (f"first_breach_{c}_s", "REAL"),
    )
) + (
    ("strategy", "TEXT"),  # PRISM accepted strategy (or abort)
    ("inverse_runs", "INTEGER"),
    ("compute_s", "REAL"),
    ("timehistory", "TEXT"),  # where the case's time histories are stored
    ("params_json", "TEXT NOT NULL"),  # the full case parameters
    ("error", "TEXT"),
)

COLUMN_NAMES = tuple(name for name, _ in COLUMNS)

DDL = "CREATE TABLE IF NOT EXISTS cases (\n  " + ",\n  ".join(f"{n} {t}" for n, t in COLUMNS) + "\n)"
INDEX_DDL = "CREATE INDEX IF NOT EXISTS cases_lookup ON cases (aircraft, type, method, constraint_)"
