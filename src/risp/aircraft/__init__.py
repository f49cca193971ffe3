"""Aircraft configurations: YAML files shipped with the package, validated by a schema."""
from .load import Aircraft, list_aircraft, load_aircraft  # noqa: F401
