"""rjcalc REST service: a FastAPI application over the :mod:`rjcalc` calculation core.

The folder ``service/`` installs as the package ``rjcalc_service`` (a top-level ``service`` would
collide with other projects'). ``rjcalc_service.main:app`` is the ASGI application
(``create_app()`` builds a fresh one). The service speaks its conventions (docs/conventions.md): SI
units with the unit in
every field name, rotor speeds in rpm, frequencies in Hz, amplitudes in metres (zero-to-peak orbit
radius).
"""
