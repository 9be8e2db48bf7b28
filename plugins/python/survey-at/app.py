"""`survey-at ‹location›`, in Python: counts the items at a location and corrects the
world model by the coverage rule — an item is forgotten only when its place was in view
in every look and it was not seen; one whose place the camera could not see stays.

Built with componentize-py against the same WIT contract as the Rust skills
(`cargo xtask build-plugins` does it); the Python SDK is skillhost's `sdk/python`.
"""

from skillhost_sdk import Descriptor, Report, export, log
from skillhost_sdk.survey import survey


class SurveyAt:
    def describe(self):
        return (
            Descriptor("survey-at", "0.1.0", "Count the items at a location, forgetting only what was seen to be gone")
            .param("location", "location", "where to look")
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


Skill = export(SurveyAt)
