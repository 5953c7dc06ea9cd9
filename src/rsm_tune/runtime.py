"""A campaign at work: its frozen spec, its target imported once, and the target's hooks.

The loops (``run``, the folder commands, ``tuners``) hold one :class:`Runtime`
and hand the modules below its :attr:`Runtime.spec` (a
:class:`rsm_tune.frozen.FrozenSpec`) and, where they make runs or read the
flights' features, its bound methods :meth:`Runtime.seeded` and
:meth:`Runtime.flight_features`: nothing below calls back up into the campaign.
:func:`flight_features` keeps the training flights' features in the store beside the runs, and
:func:`scheduled_gains` looks the held-out flights' gains up in an optimum's schedule.
"""
from __future__ import annotations

from .errors import InputError
from .frozen import FrozenSpec, checked_features
from .store import Store
from .targets import declared, import_target, seeded, seeding

_UNSET = object()


class Runtime:
    """The loaded target and hooks of one campaign.

    Parameters
    ----------
    spec : FrozenSpec
        The campaign's parts (:attr:`rsm_tune.campaign.Campaign.frozen`).
    """

    def __init__(self, spec: FrozenSpec):
        self.spec = spec
        self._target = None
        self._hook = _UNSET
        self._features: dict = {}

    def target(self):
        """The campaign's target (:func:`rsm_tune.targets.import_target`), imported on first use."""
        if self._target is None:
            self._target = import_target(self.spec.spec.target, self.spec.folder, f"{self.spec.path}: target")
        return self._target

    def seed_hook(self):
        """The target's ``seeded`` hook, or None (also when the target does not import); looked up once."""
        if self._hook is _UNSET:
            try:
                self._hook = seeding(self.target())
            except InputError:
                self._hook = None
        return self._hook

    def seeded(self, params: dict, identity) -> dict:
        """A run's ``params`` (its levels as declared) with its seed, where the target is random (see
        :mod:`rsm_tune.targets`)."""
        return seeded(self.seed_hook(), declared(self.spec.level_values, params), self.spec.spec.design.seed, identity)

    def flight_features(self, scenarios: list[dict] | None = None, where: str = "scenarios") -> dict[str, dict]:
        """Scenario name -> its features, for the training scenarios or ``scenarios`` (held-out flights); each
        scenario's computed once (:func:`rsm_tune.frozen.checked_features`)."""
        return checked_features(self.spec, self.target, self.spec.scenarios if scenarios is None else scenarios,
                                where, self._features)


#: the store's meta key of the training flights' features (:func:`flight_features`)
FEATURES_META = "features"


def flight_features(rt: Runtime, store: Store) -> dict:
    """The training scenarios' features (scenario name -> {feature: value}; ``{}`` when they have none),
    computed once per scenario (:meth:`rsm_tune.runtime.Runtime.flight_features`) and stored with the runs
    (the store's meta ``features``, written only when it differs and the store can be written).  A folder
    read where its target does not import uses the stored ones."""
    saved = store.get_meta(FEATURES_META)
    try:
        feats = rt.flight_features()
    except InputError:
        if isinstance(saved, dict) and set(saved) == {sc["name"] for sc in rt.spec.scenarios}:
            return saved
        raise
    if feats and any(feats.values()) and saved != feats and not store.read_only:
        store.set_meta(FEATURES_META, feats)
    return feats if any(feats.values()) else {}


def scheduled_gains(rt: Runtime, optimum, scenarios: list[dict]) -> dict:
    """Held-out scenario name -> the gains the optimum's (an :class:`rsm_tune.optimum.Optimum`) schedule gives
    for its features (``{}`` without a schedule): the ``scheduled`` point of the held-out validation."""
    if optimum.schedule is None:
        return {}
    schedule = optimum.schedule
    features = rt.flight_features(scenarios, "validation.scenarios")
    return {name: schedule.lookup(z).params for name, z in features.items()}
