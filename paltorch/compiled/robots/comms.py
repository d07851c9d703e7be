"""Team messages of the PAL robots as one int64 code, scalar; twin of ``paltorch.robots.comms``.

``code = (target + 1) + ID_RADIX * (attacker + 1)``, ``NO_MESSAGE`` (-1) when neither is sent
(DESIGN §3.3, spec §12.2). Same numbers as the torch functions; nothing differs.
"""

from __future__ import annotations

from paltorch.arena.commands import NO_MESSAGE
from paltorch.compiled.arena.jit import jit
from paltorch.robots.comms import ID_RADIX

_CODE_LIMIT = ID_RADIX * ID_RADIX  # codes at or above this are not PAL messages


@jit
def encode(target: int, attacker: int) -> int:
    """``comms.encode``: the code of a target and an attacker id (-1 = not sent)."""
    if target < 0 and attacker < 0:
        return NO_MESSAGE
    return (target + 1) + ID_RADIX * (attacker + 1)


@jit
def decode(code: int, num_robots: int) -> tuple[int, int]:
    """``comms.decode``: (target, attacker) of a code, -1 where absent or not a robot id below ``num_robots``."""
    if code < 0 or code >= _CODE_LIMIT:
        return -1, -1
    target = code % ID_RADIX - 1
    attacker = code // ID_RADIX - 1
    return (target if target < num_robots else -1), (attacker if attacker < num_robots else -1)
