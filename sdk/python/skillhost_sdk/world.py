"""The world model: read entities and relations, record what the skill changed.

Writes are buffered by the host and commit together when the exported call returns.
"""

from componentize_py_types import Err
from wit_world.imports import types as wit_types
from wit_world.imports import world_model as wm

from .errors import WorldError


class Entity:
    """An entity as the world model knows it: id, kind, pose, size, attributes."""

    def __init__(self, e: wm.Entity):
        self.id, self.kind, self.pose, self.size = e.id, e.kind, e.pose, e.size
        self.attributes = {a.name: value_in(a.value) for a in e.attributes}

    def attribute(self, name: str):
        """The attribute's value, or ``None``."""
        return self.attributes.get(name)


def value_in(v):
    """A WIT value as a Python value."""
    return v.value


def value_out(v) -> wit_types.Value:
    """A Python value as a WIT value."""
    if isinstance(v, bool):
        return wit_types.Value_Boolean(value=v)
    if isinstance(v, int):
        return wit_types.Value_Integer(value=v)
    if isinstance(v, float):
        return wit_types.Value_Number(value=v)
    return wit_types.Value_Text(value=str(v))


def _call(f, *args):
    try:
        return f(*args)
    except Err as e:
        raise WorldError(e.value) from None


def get(id: str) -> Entity:
    """The entity with this id; :class:`WorldError` if there is none."""
    return Entity(_call(wm.get, id))


def find(kind=None, at=None, near=None, attribute=None):
    """Entities matching every filter given: a kind (or a parent kind), ``at`` a
    location (in its footprint), ``near=(Vec3, radius)``, ``attribute=(name, value)``."""
    q = wm.Query(
        kind=kind,
        attribute=None if attribute is None else wit_types.Attribute(name=attribute[0], value=value_out(attribute[1])),
        near=None if near is None else wm.Sphere(center=near[0], radius=near[1]),
        at=at,
    )
    return [Entity(e) for e in _call(wm.find, q)]


def relations(name=None, subject=None, object=None):
    """Relations matching each given part, as (name, subject, object) triples."""
    return [(r.name, r.subject, r.object) for r in wm.relations(name, subject, object)]


def set_pose(id: str, pose) -> None:
    """Records a new pose."""
    _call(wm.set_pose, id, pose)


def set_attribute(id: str, name: str, value) -> None:
    """Records an attribute value."""
    _call(wm.set_attribute, id, wit_types.Attribute(name=name, value=value_out(value)))


def remove(id: str) -> None:
    """Forgets an entity (and its relations)."""
    _call(wm.remove_entity, id)
