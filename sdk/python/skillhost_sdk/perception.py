"""Perception: what the sensor saw, and which parts of the asked region it covered."""

from componentize_py_types import Err
from wit_world.imports import perception as wit

from .errors import PrimitiveError

Region = wit.Region
Visibility = wit.Visibility

#: Labels of the signs fixtures carry (markers, status lights), not items.
FIXTURE_SIGNS = ("marker", "status-light", "fill-level")


def observe(region, probes):
    """Detections in ``region`` plus, for each probe point, whether it was visible,
    out of view or occluded; :class:`PrimitiveError` on failure."""
    try:
        return wit.observe(region, list(probes))
    except Err as e:
        raise PrimitiveError(e.value) from None


def is_fixture_sign(d) -> bool:
    """Whether a detection is a fixture's sign rather than an item."""
    return d.kind in FIXTURE_SIGNS
