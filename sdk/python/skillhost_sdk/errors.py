"""Errors a skill raises or meets, with readable messages (the Rust SDK's Display)."""

from wit_world.imports import types as wit_types


def message(e) -> str:
    """A sentence for a WIT world or primitive error value."""
    t = wit_types
    if isinstance(e, t.WorldError_NotFound):
        return f"no entity `{e.value}` in the world model"
    if isinstance(e, t.WorldError_AlreadyExists):
        return f"entity `{e.value}` exists already"
    if isinstance(e, t.WorldError_InvalidArgument):
        return f"refused by the world model: {e.value}"
    if isinstance(e, t.PrimitiveError_Unsupported):
        return f"unsupported: {e.value}"
    if isinstance(e, t.PrimitiveError_InvalidArgument):
        return f"invalid argument: {e.value}"
    if isinstance(e, t.PrimitiveError_Unreachable):
        return f"unreachable: {e.value}"
    if isinstance(e, t.PrimitiveError_Collision):
        return f"collision with {e.value.obstacle}"
    if isinstance(e, t.PrimitiveError_Failed):
        return f"failed: {e.value}"
    return str(e)


class StepFailure(Exception):
    """Raised by ``execute``: the step that failed and why (and the primitive error
    behind it, if any)."""

    def __init__(self, step: str, reason: str, cause=None):
        super().__init__(f"{step}: {reason}")
        self.step, self.reason, self.cause = step, reason, cause


class WorldError(Exception):
    """A world-model operation was refused; nothing changed."""

    def __init__(self, wit):
        super().__init__(message(wit))
        self.wit = None  # not a primitive error: no `cause`
        self.value = wit


class PrimitiveError(Exception):
    """A primitive (arm, gripper, base, perception) did not do what was asked."""

    def __init__(self, wit):
        super().__init__(message(wit))
        self.wit = wit
