"""Looking at a location and correcting the world model by the coverage rule, as the
Rust SDK's ``survey``: an item the model has there is forgotten only when its place was
in view in every look and it was not seen; one whose place was out of view or hidden
stays in the model."""

from wit_world.imports.types import Vec3

from . import contract, math, perception, world

#: Looks before an item whose place was in view counts as gone.
LOOKS = 3
#: How far a detection may be from an item's modelled centre to be that item [m].
MATCH_RADIUS = 0.08
SURVEY_HEIGHT = 0.4
MARGIN = 0.1


class Survey:
    """What a survey found: ids ``seen``, ``not_in_view`` (kept), ``gone`` (removed),
    and ``unknown`` (detections matching no modelled item, the most in one look)."""

    def __init__(self):
        self.seen, self.not_in_view, self.gone, self.unknown = [], [], [], 0


def is_item(d, e) -> bool:
    """Whether detection ``d`` is the modelled item ``e``: by code, else by model name
    near its modelled place."""
    near = math.distance(d.pose.position, e.pose.position) <= MATCH_RADIUS
    return d.label == e.id or (near and d.label is not None and d.label == e.attribute(contract.MODEL))


def survey(location: str) -> Survey:
    """Looks at ``location`` (then aimed at each item not yet seen) and applies the
    coverage rule to the items the model has there."""
    place = world.get(location)
    modelled = world.find(kind="item", at=location)
    region = perception.Region(
        center=math.offset(place.pose, 0.0, 0.0, SURVEY_HEIGHT / 2),
        size=Vec3(x=place.size.x + MARGIN, y=place.size.y + MARGIN, z=SURVEY_HEIGHT),
    )
    probes = [e.pose.position for e in modelled]
    seen = [False] * len(modelled)
    visible = [0] * len(modelled)
    unknown = 0
    for _ in range(LOOKS):
        look = perception.observe(region, probes)
        items = [d for d in look.detections if not perception.is_fixture_sign(d)]
        for k, e in enumerate(modelled):
            seen[k] = seen[k] or any(is_item(d, e) for d in items)
            visible[k] += look.probes[k] == perception.Visibility.VISIBLE
        unknown = max(unknown, sum(1 for d in items if not any(is_item(d, e) for e in modelled)))
        if all(seen):
            break
    for k, e in enumerate(modelled):
        if seen[k] or visible[k] >= LOOKS:
            continue
        aimed = perception.Region(center=e.pose, size=math.grown(e.size, 2 * MARGIN))
        visible[k] = 0
        for _ in range(LOOKS):
            if seen[k]:
                break
            look = perception.observe(aimed, [e.pose.position])
            seen[k] = any(not perception.is_fixture_sign(d) and is_item(d, e) for d in look.detections)
            visible[k] += look.probes[0] == perception.Visibility.VISIBLE
    out = Survey()
    out.unknown = unknown
    for k, e in enumerate(modelled):
        if seen[k]:
            out.seen.append(e.id)
        elif visible[k] >= LOOKS:
            world.remove(e.id)
            out.gone.append(e.id)
        else:
            out.not_in_view.append(e.id)
    return out
