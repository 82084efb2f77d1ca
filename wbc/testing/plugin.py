"""pytest fixtures of :mod:`wbc.testing` (registered by the ``pytest11`` entry point ``wbc``):

* ``wbc_robot``: each built-in floating-base robot in turn (HURON, bent-knee HURON, Talos legs);
* ``random_state``: one reproducible (q, v) of ``wbc_robot``.

A test then reads ``def test_my_task(wbc_robot): check_task(MyTask(...), wbc_robot, quantity)``.
"""

from __future__ import annotations

import pytest

BUILT_IN = ("huron", "huron_bent", "talos_legs")
_cache: dict = {}


@pytest.fixture(params=BUILT_IN)
def wbc_robot(request):
    import robots

    if request.param not in _cache:
        _cache[request.param] = robots.load(request.param)
    return _cache[request.param]


@pytest.fixture
def random_state(wbc_robot):
    from .states import random_states

    return random_states(wbc_robot, 1, seed=0)[0]
