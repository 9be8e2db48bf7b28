"""`{{name}} ‹location›`: counts the items at a location and corrects the world model by
the coverage rule — an item is forgotten only when its place was in view in every look
and it was not seen; one whose place the camera could not see stays in the model.

Written with skillhost's Python SDK (`skillhost_sdk`), built into a WebAssembly
component by componentize-py against the skillhost WIT contract.
"""

from skillhost_sdk import Descriptor, Report, export, log
from skillhost_sdk.survey import survey


class {{type}}:
    def describe(self):
        # Parameters, preconditions, effects and cost in the descriptor language; a
        # sensing skill declares no effects, so the planner does not plan with it.
        return Descriptor("{{name}}", "0.1.0", "{{summary}}").param(
            "location", "location", "where to count"
        )

    def execute(self, args):
        at = args.entity("location")
        s = survey(at)
        seen = len(s.seen) + s.unknown
        log(f"{at}: seen {s.seen}, not in view {s.not_in_view}, gone {s.gone}")
        return (
            Report(f"{seen} items seen at {at}; {len(s.not_in_view)} not in view (kept); {len(s.gone)} gone")
            .value("seen", seen)
            .value("not-in-view", len(s.not_in_view))
            .value("gone", len(s.gone))
        )


# The component's export: componentize-py looks for `Skill` in this module.
Skill = export({{type}})
