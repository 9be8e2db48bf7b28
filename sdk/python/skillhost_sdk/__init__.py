"""Write skillhost skills in Python.

The same WIT contract as the Rust SDK (``skillhost:skill``), built into a WebAssembly
component by ``componentize-py``. A skill is a class with ``describe`` and ``execute``
(and, if it needs them, ``check_preconditions`` and ``check_postconditions``), turned
into the component's export with :func:`export`::

    from skillhost_sdk import Descriptor, Report, StepFailure, export, world

    class Look:
        def describe(self):
            return Descriptor("look", "0.1.0", "Read an entity").param("object", "item", "what")

        def execute(self, args):
            e = world.get(args.entity("object"))
            return Report(f"found {e.id}")

    Skill = export(Look)

Build with ``componentize-py -d <skillhost>/wit -w skill-plugin componentize --stub-wasi
app -p . -p <skillhost>/sdk/python -o my_skill.wasm``. ``--stub-wasi`` leaves out every
WASI import (the host refuses network access, and a skill has no use for files): use
:func:`log` instead of ``print``.

Modules mirror the Rust SDK's: :mod:`skillhost_sdk.world` (the world model),
:mod:`skillhost_sdk.perception`, :mod:`skillhost_sdk.contract` (the attributes and
relations the host and planner rely on), :mod:`skillhost_sdk.survey` (the coverage
rule), :mod:`skillhost_sdk.math` (poses).
"""

from componentize_py_types import Err
from wit_world import exports
from wit_world.exports import skill as wit_skill
from wit_world.imports import log as wit_log
from wit_world.imports import types as wit_types

from .errors import StepFailure, WorldError, PrimitiveError, message
from . import contract, math, perception, survey, world

__all__ = [
    "Args", "Capability", "ConditionFailure", "Descriptor", "PrimitiveError", "Report",
    "StepFailure", "WorldError", "contract", "export", "log", "math", "perception",
    "survey", "world",
]

#: Robot capabilities a descriptor may require (``Capability.ARM``, …).
Capability = wit_types.Capability


class Descriptor:
    """A skill's descriptor, built step by step like the Rust SDK's."""

    def __init__(self, name: str, version: str, summary: str):
        self.name, self.version, self.summary = name, version, summary
        self.params = []
        self._pre, self._holds, self._effects, self._cost = "(and)", [], "(and)", "1"
        self.capabilities = []

    def param(self, name: str, type_name: str, description: str) -> "Descriptor":
        """Adds a parameter: a kind of the world model (``item``, ``location``, …)."""
        self.params.append(wit_skill.Parameter(name=name, type_name=type_name, description=description))
        return self

    def preconditions(self, condition: str) -> "Descriptor":
        """Sets the declarative preconditions (the descriptor language)."""
        self._pre = condition
        return self

    def holds(self, condition: str) -> "Descriptor":
        """Adds a hold condition, checked by the host after every motion."""
        self._holds.append(condition)
        return self

    def effects(self, effect: str) -> "Descriptor":
        """Sets the declarative effects."""
        self._effects = effect
        return self

    def cost(self, cost: str) -> "Descriptor":
        """Sets the cost (a numeric expression)."""
        self._cost = cost
        return self

    def requires(self, capability) -> "Descriptor":
        """Requires a robot capability."""
        self.capabilities.append(capability)
        return self

    def _wit(self) -> wit_skill.Descriptor:
        pre = self._pre
        if self._holds:
            pre = "(and {} {})".format(pre, " ".join(f"(over all {h})" for h in self._holds))
        return wit_skill.Descriptor(
            name=self.name, version=self.version, summary=self.summary,
            parameters=self.params, preconditions=pre, effects=self._effects,
            cost=self._cost, capabilities=self.capabilities)


class Args:
    """The arguments of a call, by parameter name (the host checked them already)."""

    def __init__(self, arguments):
        self._by_name = {a.name: a.value for a in arguments}

    def entity(self, name: str) -> str:
        """The entity id given for ``name``."""
        v = self._by_name[name]
        if not isinstance(v, wit_skill.ArgumentValue_Entity):
            raise StepFailure("read arguments", f"argument `{name}` is not an entity")
        return v.value

    def number(self, name: str) -> float:
        """The number given for ``name``."""
        v = self._by_name[name]
        if not isinstance(v, wit_skill.ArgumentValue_Number):
            raise StepFailure("read arguments", f"argument `{name}` is not a number")
        return v.value


class ConditionFailure:
    """A pre- or postcondition that did not hold, and why."""

    def __init__(self, condition: str, reason: str):
        self.condition, self.reason = condition, reason


class Report:
    """What ``execute`` reports on success: a summary line and measured values."""

    def __init__(self, summary: str):
        self.summary = summary
        self.values = []

    def value(self, name: str, value) -> "Report":
        """Adds a measured value (bool, int, float or str)."""
        self.values.append(wit_types.Attribute(name=name, value=world.value_out(value)))
        return self


def log(message: str, level: str = "info") -> None:
    """Writes a line to the host's log (``debug``, ``info``, ``warn``, ``error``)."""
    wit_log.log(wit_log.Level[level.upper()], message)


def _conditions(failures):
    if failures:
        raise Err([wit_skill.ConditionFailure(condition=f.condition, reason=f.reason) for f in failures])


def export(cls):
    """The component's ``Skill`` export for a skill class (a new instance per
    execution, as the host makes a fresh component instance per execution)."""
    state = {}

    def instance():
        if "skill" not in state:
            state["skill"] = cls()
        return state["skill"]

    class Skill(exports.Skill):
        def describe(self):
            return cls().describe()._wit()

        def check_preconditions(self, arguments):
            check = getattr(instance(), "check_preconditions", None)
            if check is not None:
                _conditions(check(Args(arguments)))

        def execute(self, arguments):
            try:
                r = instance().execute(Args(arguments))
            except StepFailure as f:
                raise Err(wit_skill.StepFailure(step=f.step, reason=f.reason, cause=f.cause))
            except (WorldError, PrimitiveError) as e:
                raise Err(wit_skill.StepFailure(step="execute", reason=str(e), cause=getattr(e, "wit", None)))
            return wit_skill.ExecutionReport(summary=r.summary, values=r.values)

        def check_postconditions(self, arguments):
            check = getattr(instance(), "check_postconditions", None)
            if check is not None:
                _conditions(check(Args(arguments)))

    return Skill
