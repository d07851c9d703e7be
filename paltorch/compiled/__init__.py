"""The compiled CPU engine: one Robocode battle as scalar numba code, run in parallel over battles.

``arena/`` and ``robots/`` mirror ``paltorch/arena/`` and ``paltorch/robots/`` module by module and
function by function (the same rule under the same name, as MuJoCo and MJX do); ``layout.py`` is
the one description of the state both engines share (the torch dataclasses' fields, as numpy
structure-of-arrays buffers that torch sees without copies). Kernels use
``numba.njit(fastmath=False, cache=True)``; robots and bullets are processed one at a time in
index order, as Robocode does (in its random order). See DESIGN §2a.
"""
