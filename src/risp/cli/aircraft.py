"""``risp aircraft list`` and ``risp aircraft show NAME``."""
from __future__ import annotations

import click

from .common import echo_json


@click.group("aircraft")
def aircraft():
    """Aircraft configurations shipped with risp (or your own YAML files)."""


@aircraft.command("list")
def list_cmd():
    """Names of the shipped aircraft."""
    from ..aircraft import list_aircraft, load_aircraft

    for name in list_aircraft():
        click.echo(f"{name:8s} {load_aircraft(name).config.description}")


def aircraft_dict(ac) -> dict:
    """The configuration as plain data, with the control ranges as limits_deg: {name: [min, max]}."""
    d = ac.config.model_dump(mode="json")
    d["limits_deg"] = ac.limits_deg_dict()
    d["source"] = ac.source
    return d


@aircraft.command("show")
@click.argument("name")
@click.option("--json", "as_json", is_flag=True, help="the whole configuration as JSON")
def show_cmd(name, as_json):
    """Show a configuration (NAME: a shipped aircraft or a path to a YAML file)."""
    from ..aircraft import load_aircraft

    ac = load_aircraft(name)
    if as_json:
        echo_json(aircraft_dict(ac))
        return
    c = ac.config
    mr = c.main_rotor
    click.echo(f"{c.name}: {c.description}  ({ac.source})")
    click.echo(f"  mass {c.mass_kg:g} kg, main rotor {c.rotation}, R {mr.radius_m:g} m, "
               f"{mr.blades} blades, Omega {mr.omega_radps:g} rad/s")
    click.echo("  control ranges (deg):")
    for k, (lo, hi) in ac.limits_deg_dict().items():
        click.echo(f"    {k:9s} {lo:7.2f} .. {hi:7.2f}")
