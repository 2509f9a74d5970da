"""The lockstep step protocol, as pure bookkeeping: which message belongs to which step.

The graph advances one control step at a time: the simulator publishes step k (stamp t_k), each
node answers t_k, and only the thrusters' answer lets the simulator integrate to t_{k+1}. So at
any moment every consumer waits for exactly one stamp, the one after its last answer, and no
genuine message can carry a later one. That gives one rule for every lockstep input, used by the
nodes and by offline re-estimation alike:

* a message stamped before the awaited step is stale (a duplicate or a replay): refused;
* a message stamped after it cannot come from the graph: refused;
* for the awaited step, the first *valid* message of each input is kept, later ones refused;
* a message that fails validation (a NaN) is refused and does not count as the step's input, so
  a foreign NaN can never stand in for the genuine sample that follows it. Only when the node
  gives up on it (`give_up_invalid`, after a wall-clock grace: the genuine graph never publishes
  an invalid lockstep message, so this never decides a clean run) does the step go on without
  that input, which the node then holds at its last valid value.

Matching is by stamp, never by arrival order, so an injected message can never shift a later
step. Every refusal is returned as a reason for the node to count on /diagnostics.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from auv_common.stamps import NS_PER_S
from auv_common.wire import MANIFEST_STATUS  # noqa: F401 - the manifest's convention lives in wire.py

MAX_BUFFERED_SAMPLES = 10_000


def step_ns_from_rate(control_rate: float) -> int:
    """The control period in integer nanoseconds, the grid every lockstep stamp lies on."""
    if not control_rate > 0.0:
        raise ValueError(f"control rate must be > 0 Hz, got {control_rate!r}")
    return round(NS_PER_S / control_rate)


def format_stamp(t_ns: int) -> str:
    return f"{t_ns / NS_PER_S:.3f} s"


def step_refusal(stamp_ns: int, expected_ns: int) -> str:
    """Why a message stamped `stamp_ns` is not an input of the awaited step ('' if it is)."""
    if stamp_ns < expected_ns:
        return f"stale stamp {format_stamp(stamp_ns)} (waiting for step {format_stamp(expected_ns)})"
    if stamp_ns > expected_ns:
        return f"stamp {format_stamp(stamp_ns)} is not the awaited step {format_stamp(expected_ns)}"
    return ""


class StepJoin:
    """The first valid message of each named input for the awaited step."""

    def __init__(self, inputs: Sequence[str], step_ns: int, first_ns: int = 0) -> None:
        if step_ns <= 0:
            raise ValueError(f"step must be > 0 ns, got {step_ns}")
        self.inputs = tuple(inputs)
        self.step_ns = int(step_ns)
        self.expected_ns = int(first_ns)
        self._held: dict[str, object] = {}
        self.invalid_seen: set[str] = set()  # inputs still missing that so far came only invalid

    def offer(self, name: str, stamp_ns: int, message: object, problem: str = "") -> str:
        """'' when the message is now held for the awaited step, else why it was refused."""
        if name not in self.inputs:
            raise KeyError(f"'{name}' is not an input of this join ({self.inputs})")
        refusal = step_refusal(stamp_ns, self.expected_ns)
        if refusal:
            return refusal
        if name in self._held:
            return problem or f"duplicate for step {format_stamp(stamp_ns)}"
        if problem:
            self.invalid_seen.add(name)
            return problem
        self._held[name] = message
        self.invalid_seen.discard(name)
        return ""

    def give_up_invalid(self) -> list[str]:
        """Inputs that came only invalid are taken as absent (None) for this step; returns them."""
        given = sorted(self.invalid_seen)
        for name in given:
            self._held[name] = None
        self.invalid_seen = set()
        return given

    def complete(self) -> bool:
        return len(self._held) == len(self.inputs)

    def grace_due(self) -> bool:
        """A missing input has so far come only invalid: time to start the node's grace."""
        return bool(self.invalid_seen)

    def missing(self) -> list[str]:
        return [name for name in self.inputs if name not in self._held]

    def held(self, name: str) -> bool:
        return name in self._held

    def take(self) -> tuple[int, dict[str, object | None]]:
        """(t_k, input -> message or None); the join then waits for t_{k+1}."""
        t_ns = self.expected_ns
        out = {name: self._held.get(name) for name in self.inputs}
        self._held = {}
        self.invalid_seen = set()
        self.expected_ns += self.step_ns
        return t_ns, out


# --------------------------------------------------------------------------- step manifest


def encode_manifest(listed: Mapping[str, Sequence[int]]) -> dict[str, str]:
    """Manifest values: for each sensor key, the stamps (ns) of the samples sent in the step."""
    return {key: " ".join(str(int(t)) for t in stamps) for key, stamps in listed.items()}


def decode_manifest(values: Mapping[str, str], keys: Iterable[str]) -> dict[str, tuple[int, ...]]:
    """Inverse of encode_manifest for the given keys (absent key: no sample). ValueError if malformed."""
    out: dict[str, tuple[int, ...]] = {}
    for key in keys:
        text = values.get(key, "")
        try:
            stamps = tuple(int(part) for part in text.split())
        except ValueError as exc:
            raise ValueError(f"manifest entry '{key}' is not a list of integer stamps: {text[:40]!r}") from exc
        if len(set(stamps)) != len(stamps):
            raise ValueError(f"manifest entry '{key}' lists a stamp twice")
        out[key] = stamps
    return out


def fusion_order(listed: Mapping[str, Sequence[int]], order: Sequence[str]) -> list[tuple[int, int, str]]:
    """(stamp, topic rank, topic) of every listed sample, in the order the estimator fuses them."""
    rank = {topic: i for i, topic in enumerate(order)}
    return sorted((t, rank[topic], topic) for topic, stamps in listed.items() for t in stamps)


@dataclass
class _Step:
    listed: dict[str, tuple[int, ...]] | None = None
    samples: dict[tuple[str, int], object] = field(default_factory=dict)


class ManifestJoin:
    """The awaited step's sensor samples, matched by (topic, stamp) against its manifest.

    Samples may arrive before or after their manifest and in any order across topics. Before the
    manifest is known, a sample stamped at or before the awaited step is kept (a delayed fix can
    carry an old stamp); once it is known, only listed samples are kept and the rest refused.
    """

    def __init__(self, topics: Sequence[str], step_ns: int, first_ns: int = 0,
                 max_buffered: int = MAX_BUFFERED_SAMPLES) -> None:
        self.topics = tuple(topics)
        self.step_ns = int(step_ns)
        self.expected_ns = int(first_ns)
        self.max_buffered = max_buffered
        self._step = _Step()
        self.invalid_seen: set[tuple[str, int]] = set()  # (topic, stamp) seen only invalid so far

    def offer_manifest(self, stamp_ns: int, listed: Mapping[str, Sequence[int]], problem: str = "") -> list[str]:
        """Refusal reasons: for the manifest itself, or for buffered samples it does not list."""
        refusal = step_refusal(stamp_ns, self.expected_ns) or problem
        if refusal:
            return [refusal]
        if self._step.listed is not None:
            return [f"duplicate manifest for step {format_stamp(stamp_ns)}"]
        self._step.listed = {topic: tuple(listed.get(topic, ())) for topic in self.topics}
        reasons = []
        for topic, t in list(self._step.samples):
            if t not in self._step.listed[topic]:
                del self._step.samples[(topic, t)]
                reasons.append(f"{topic}: stamp {format_stamp(t)} is not in the manifest of step "
                               f"{format_stamp(stamp_ns)}")
        self.invalid_seen = {(topic, t) for topic, t in self.invalid_seen if t in self._step.listed[topic]}
        return reasons

    def offer_sample(self, topic: str, stamp_ns: int, message: object, problem: str = "") -> str:
        """'' when kept for the awaited step, else why it was refused."""
        listed = self._step.listed
        if listed is not None and stamp_ns not in listed[topic]:
            return f"stamp {format_stamp(stamp_ns)} is not in the manifest of step {format_stamp(self.expected_ns)}"
        if listed is None and stamp_ns > self.expected_ns:
            return f"stamp {format_stamp(stamp_ns)} is after the awaited step {format_stamp(self.expected_ns)}"
        key = (topic, stamp_ns)
        if key in self._step.samples:
            return problem or f"duplicate sample at {format_stamp(stamp_ns)}"
        if len(self._step.samples) + len(self.invalid_seen) >= self.max_buffered:
            return f"more than {self.max_buffered} samples waiting for step {format_stamp(self.expected_ns)}"
        if problem:
            self.invalid_seen.add(key)
            return problem
        self._step.samples[key] = message
        self.invalid_seen.discard(key)
        return ""

    def give_up_invalid(self) -> list[str]:
        """Listed samples that came only invalid are left out of this step; returns them (topic@stamp)."""
        if self._step.listed is None:
            return []
        given = sorted(self.invalid_seen)
        for key in given:
            self._step.samples[key] = None
        self.invalid_seen = set()
        return [f"{topic}@{format_stamp(t)}" for topic, t in given]

    def manifest_held(self) -> bool:
        return self._step.listed is not None

    def missing(self) -> list[str]:
        """What the awaited step still needs: the manifest, or listed samples (topic@stamp)."""
        listed = self._step.listed
        if listed is None:
            return ["manifest"]
        return [f"{topic}@{format_stamp(t)}" for topic, stamps in listed.items() for t in stamps
                if (topic, t) not in self._step.samples]

    def complete(self) -> bool:
        return self._step.listed is not None and not self.missing()

    def grace_due(self) -> bool:
        """A listed sample has so far come only invalid: time to start the node's grace."""
        return self._step.listed is not None and bool(self.invalid_seen)

    def take(self) -> tuple[int, list[tuple[int, str, object]]]:
        """(t_k, [(stamp, topic, message)] in fusion order, listed samples that never came valid left out)."""
        listed = self._step.listed or {}
        samples = self._step.samples
        batch = [(t, topic, samples[(topic, t)]) for t, _rank, topic in fusion_order(listed, self.topics)
                 if samples.get((topic, t)) is not None]
        t_ns = self.expected_ns
        self._step = _Step()
        self.invalid_seen = set()
        self.expected_ns += self.step_ns
        return t_ns, batch
