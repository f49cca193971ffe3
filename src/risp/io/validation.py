"""One-line messages from pydantic validation errors: '<source>: <field.path>: <message>'."""
from pydantic import ValidationError


def first_error_line(exc: ValidationError, source: str) -> str:
    errors = exc.errors()
    if not errors:
        return f"{source}: invalid"
    e = errors[0]
    loc = ".".join(str(part) for part in e.get("loc", ())) or "<root>"
    msg = e.get("msg", "invalid value")
    if e.get("type") == "extra_forbidden":
        msg = "unknown field"
    elif e.get("type") == "missing":
        msg = "missing field"
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{source}: {loc}: {msg}{more}"
