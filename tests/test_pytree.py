"""``_pytree``: converters, then every ``__check_init__`` of the MRO, base classes first (as
equinox runs them), so a mixin's checks need no call from the subclass."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from fuzzadapt._pytree import field, pytree_dataclass
from fuzzadapt.config import build, load_scenario
from fuzzadapt.controllers import FuzzyApproximator, KnownDirectionController
from fuzzadapt.errors import ConfigError
from fuzzadapt.fuzzy import GridBasis

CALLS = []


class Positive:
    """A mixin with a check of its own: ``a > 0``."""

    def __check_init__(self):
        CALLS.append(("Positive", float(self.a)))
        if not self.a > 0:
            raise ConfigError("`a` must be > 0")


class Unused:
    """Defines no check: nothing is called for it."""


@pytree_dataclass
class Pair(Unused, Positive):
    a: jnp.ndarray = field(converter=lambda value, *, name, owner: jnp.asarray(float(value)))
    b: jnp.ndarray = field(converter=lambda value, *, name, owner: jnp.asarray(float(value)))

    def __check_init__(self):
        CALLS.append(("Pair", float(self.b)))
        if not self.b > self.a:
            raise ConfigError("`b` must exceed `a`")


@pytree_dataclass
class Triple(Pair):
    c: jnp.ndarray = 0.0


def test_every_check_of_the_mro_runs_base_first():
    CALLS.clear()
    Pair(1.0, 2.0)
    assert CALLS == [("Positive", 1.0), ("Pair", 2.0)]
    CALLS.clear()
    Triple(1.0, 2.0)  # defines none itself: its bases' checks, once each
    assert CALLS == [("Positive", 1.0), ("Pair", 2.0)]


@pytest.mark.parametrize("a,b,message", [(-1.0, 2.0, "`a`"), (1.0, 0.5, "`b`")])
def test_the_mixin_and_the_subclass_both_refuse(a, b, message):
    CALLS.clear()
    with pytest.raises(ConfigError, match=message):
        Pair(a, b)
    assert CALLS[0][0] == "Positive"  # the mixin first: a bad `a` never reaches Pair's check


def test_unflattening_runs_no_check():
    pair = Pair(1.0, 2.0)
    CALLS.clear()
    leaves, treedef = jax.tree_util.tree_flatten(pair)
    jax.tree_util.tree_unflatten(treedef, [-x for x in leaves])
    jax.jit(lambda p: p.a + p.b)(pair)
    assert CALLS == []


def test_the_controllers_run_their_mixins_check():
    loop, _ = build(load_scenario("robot-deadzone"))
    c = loop.controller
    one = (FuzzyApproximator(GridBasis(lo=[-2.0], hi=[2.0], sets=3), ("x1",)),)
    kwargs = {f.name: getattr(c, f.name) for f in dataclasses.fields(c) if f.name not in ("nussbaum", "zeta0")}
    known = KnownDirectionController(**kwargs, direction=np.ones(2))
    with pytest.raises(ConfigError, match="one fuzzy system per output"):  # ControllerMixin's
        dataclasses.replace(known, approximators=one)
    with pytest.raises(ConfigError, match="direction"):  # its own
        dataclasses.replace(known, direction=np.array([1.0, 0.5]))
