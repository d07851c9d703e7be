"""The compiled CPU engine: one Robocode battle as scalar numba code, run in parallel over battles.

``arena/`` and ``robots/`` mirror ``paltorch/arena/`` and ``paltorch/robots/`` module by module and
function by function (the same rule under the same name, as MuJoCo and MJX do); ``layout.py`` is
the one description of the state both engines share (the torch dataclasses' fields, as numpy
structure-of-arrays buffers that torch sees without copies). Kernels use
``numba.njit(fastmath=False, cache=True)``; robots and bullets are processed one at a time in
index order, as Robocode does (in its random order). See DESIGN §2a.
"""

import os as _os

import numba as _numba

# numba's "workqueue" threading layer: no OpenMP runtime of its own beside torch's, and when another
# process holds a core a parallel call slows down instead of waiting on a starved thread (OpenMP's
# layer collapsed to 142 battle-turns/s at B = 1 in that case; notes/compiled-engine.md). A user's
# NUMBA_THREADING_LAYER wins.
if "NUMBA_THREADING_LAYER" not in _os.environ:
    _numba.config.THREADING_LAYER = "workqueue"
