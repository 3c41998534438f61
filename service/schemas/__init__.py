"""Request and response models of the service (pydantic v2), one module per analysis.

Requests map one way onto the frozen core dataclasses (``to_core()``); responses are built from
core results (``from_core()``). Field names carry their unit (docs/conventions.md).
"""
