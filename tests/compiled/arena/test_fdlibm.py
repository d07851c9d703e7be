"""The fdlibm port against Java (cases computed by OpenJDK 17), special values, the C library, and the traces."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import numba
import numpy as np
import pytest

from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.angles import normal_relative_angle

TRACE_DIR = Path(__file__).resolve().parents[2] / "data" / "robocode"


def _d(bits: int) -> float:
    return struct.unpack("<d", struct.pack("<Q", bits))[0]


def _bits(x: float) -> int:
    return struct.unpack("<Q", struct.pack("<d", x))[0]


# (y, x, StrictMath.atan2(y, x)) and (x, y, StrictMath.hypot(x, y)) as raw bits, from OpenJDK 17.0.15
# (Math.atan2 / Math.hypot gave the same bits): random inputs where the C library's result differs.
_JAVA_ATAN2 = (
    (0x408C4CDACE01B7F4, 0xC0A40AC3BA3416AD, 0x40066AFBF8D005C4),  # arena-sized
    (0xC07C4E28685AAC90, 0x409EA47374385C70, 0xBFCD0CD3BAFEE960),
    (0x40A0CD9F1B2FC320, 0xC093B9608B769537, 0x4000CFF3DD2348B2),
    (0x4090E9996F6B2924, 0xC07B27237EF14138, 0x3FFF3D61CABE3656),
    (0x409B991B88D34CDC, 0x4092A7DDCD037D28, 0x3FEF3E751BCAAD7E),
    (0xC0A599834E6CF8AD, 0x408F8A5C71F1B90C, 0xBFF38846DF295A9E),
    (0x40A199BBD68387AE, 0xC091760F47F3A208, 0x4000400B7FAE7C4A),
    (0x408B962F5D4BAD64, 0x40A71D26B9DDDB12, 0x3FD28ED533B4F3EA),
    (0xC0856A02C155C220, 0x408F9F5492A20810, 0xBFE30C438EA8491D),
    (0xC0A6613EAF5D06F4, 0xC06CBA8149ACDC90, 0xBFFA69E6A2548FD9),
    (0xC084726A0C431A48, 0x40A169104DF4C292, 0xBFD246E47E260DA9),
    (0xC0A3A9063E227359, 0xC0730E026F2C44E0, 0xBFFB0FCE467CBD98),
    (0xB0E07BEA1E11F240, 0x9F15AE1CCF19CE68, 0xBFF921FB54442D19),  # |y / x| > 2^60, both negative
    (0xFBC83A17A63E1B76, 0xA9227EE59171F7F9, 0xBFF921FB54442D19),
    (0x6514600504F1A5B9, 0x80F9E0638C2A1971, 0x3FF921FB54442D19),
    (0xC1E2ADFEADEFABEE, 0xAC53394EE88CC942, 0xBFF921FB54442D19),
    (0xF628406CFA017D7E, 0xC0995877D5325D0F, 0xBFF921FB54442D19),
    (0x036D477242C00143, 0x80EBDB657B97267C, 0x3FF921FB54443C52),  # tiny and subnormal
    (0x8285DF3B282E8ACD, 0x800000000136CE18, 0xBFF921FB54442D19),
    (0x00B1C68E8C46231A, 0x800000027BFE5F57, 0x3FF921FB54D34ACB),
    (0x02CD748597F86C8E, 0x80004885C7A40E69, 0x3FF921FB54442D1E),
)
_JAVA_HYPOT = (
    (0xC09084037E2C6769, 0xC0A05DCF5673C3C8, 0x40A254EC714A0B2D),  # arena-sized
    (0xC07C4E28685AAC90, 0x409EA47374385C70, 0x409F72E7EC36F4BB),
    (0xC09F1ED6C28F3DCC, 0xC0A1F2D9B82775E4, 0x40A7C124362115D5),
    (0xC0A15FEAD6847477, 0xC097A93E76364E96, 0x40A50520528745C3),
    (0xC08A7AFBEB9FA968, 0x40A202505D7AA974, 0x40A32FF0BE7DA90E),
    (0x40A574C642322094, 0xC0A05CF2FA3785E2, 0x40AAFBCFDC04A3B6),
    (0xC0842DCFFDFB9510, 0xC082F1041BC347AC, 0x408BAD18642DD1AF),
    (0x4065316B7B2A0F10, 0xC0A090C50020E60D, 0x40A09E4DF88E9562),
    (0x406515033DB22700, 0x40A66E03D1506028, 0x40A677EA00BEECCF),
    (0xC096653C3A6CCF37, 0xC088FE68F57672E0, 0x4099A56EA0FE8BA3),
    (0x41A771D7883EDCA0, 0xC0F5F58254FFC735, 0x41A771D7B1616AAF),  # wide exponents
    (0x1ABB660305A1449B, 0x9B87CC39A3A4C0DC, 0x1B87CC39A796297D),
    (0xE076ED7065F90BCB, 0x5ED082E5B1101CAB, 0x6076ED7065F90BCC),  # a > 2^500: scaled by 2^-600
    (0xFEE741C3CE73ECC2, 0xFDE3C78F7F47B5E0, 0x7EE741C3CE7C55FC),
    (0x8C5033E289D39E0E, 0x8B6AD7FD310910F2, 0x0C5033E28A2C9053),
    (0x842115DA9E62FFDE, 0x049D24B233FE8A64, 0x049D24C63C55EF7F),  # b < 2^-500: scaled by 2^600
    (0x0112CAC9753D7D45, 0x005CB06FEC6E1A86, 0x0112CAC98B23B824),
    (0x00E4A010299BE071, 0x0110AA12F4BB7B5C, 0x0110DCD3CBD8F5DE),
    (0x00DD5797CF60E775, 0x0004BE6DF5C4EEB9, 0x00DD5797CFC31333),  # subnormal b: scaled by 2^1022
    (0x8003311686E79FE8, 0x809A9B34A64CF239, 0x009A9B34D74F79C6),
)


def test_java_atan2_bit_for_bit():
    for y, x, want in _JAVA_ATAN2:
        got = fdlibm.atan2(_d(y), _d(x))
        assert _bits(got) == want, (hex(y), hex(x), got.hex(), _d(want).hex())
        assert _bits(math.atan2(_d(y), _d(x))) != want  # the C library is 1 ulp off here


def test_java_hypot_bit_for_bit():
    for x, y, want in _JAVA_HYPOT:
        got = fdlibm.hypot(_d(x), _d(y))
        assert _bits(got) == want, (hex(x), hex(y), got.hex(), _d(want).hex())
        assert _bits(fdlibm.hypot(_d(y), _d(x))) == want
        assert _bits(math.hypot(_d(x), _d(y))) != want


PI, HALF, QUARTER = math.pi, math.pi / 2, math.pi / 4
INF, NAN = math.inf, math.nan


@pytest.mark.parametrize(
    ("y", "x", "want"),
    [
        (0.0, 1.0, 0.0), (-0.0, 1.0, -0.0), (0.0, 0.0, 0.0), (-0.0, 0.0, -0.0), (0.0, 5.0, 0.0), (-0.0, INF, -0.0),
        (0.0, -0.0, PI), (-0.0, -0.0, -PI), (0.0, -3.0, PI), (-0.0, -INF, -PI),
        (2.0, 0.0, HALF), (-2.0, -0.0, -HALF), (INF, 3.0, HALF), (-INF, -3.0, -HALF),
        (INF, INF, QUARTER), (-INF, INF, -QUARTER), (INF, -INF, 3 * QUARTER), (-INF, -INF, -3 * QUARTER),
        (7.0, INF, 0.0), (-7.0, INF, -0.0), (7.0, -INF, PI), (-7.0, -INF, -PI),
        (1.0, 1.0, QUARTER), (-1.0, -1.0, -3 * QUARTER),
        (1e300, 1e-300, HALF), (1e-300, -1e300, PI), (-1e-300, -1e300, -PI), (1e-300, 1e300, 0.0),
        (5e-324, 1.0, 5e-324), (-5e-324, 5e-324, -QUARTER), (5e-324, -5e-324, 3 * QUARTER),
        (NAN, 1.0, NAN), (1.0, NAN, NAN), (NAN, INF, NAN),
    ],
)  # fmt: skip
def test_atan2_special_values(y, x, want):
    got = fdlibm.atan2(y, x)
    if math.isnan(want):
        assert math.isnan(got)
    else:
        assert got == want and math.copysign(1.0, got) == math.copysign(1.0, want), got


def test_atan2_quirk_of_huge_ratios_in_the_third_quadrant():
    # |y / x| > 2^60 with x < 0 and y < 0: (pi/2 + pi_lo / 2 - pi_lo) - pi is 1 ulp beyond -pi/2
    assert fdlibm.atan2(-1e300, -1e-300) == -math.nextafter(HALF, 4.0)
    assert fdlibm.atan2(-1e300, 1e-300) == -HALF


@pytest.mark.parametrize(
    ("x", "y", "want"),
    [
        (3.0, 4.0, 5.0), (-3.0, -4.0, 5.0), (0.0, -0.0, 0.0), (-0.0, 0.0, 0.0), (0.0, 7.5, 7.5), (-2.0, 0.0, 2.0),
        (INF, NAN, INF), (NAN, -INF, INF), (-INF, 1.0, INF), (NAN, 1.0, NAN), (1.0, NAN, NAN),
        (1e300, 1.0, 1e300), (1e308, 1e308, 1.4142135623730951e308), (1e-320, 1e-320, 1.414e-320),
        (5e-324, 5e-324, 5e-324), (5e-324, 0.0, 5e-324), (1.7976931348623157e308, 1.0, 1.7976931348623157e308),
    ],
)  # fmt: skip
def test_hypot_special_values(x, y, want):
    got = fdlibm.hypot(x, y)
    if math.isnan(want):
        assert math.isnan(got)
    else:
        assert got == want, got
        assert math.copysign(1.0, got) == 1.0


@numba.njit(cache=False)
def _ulps_against_c(ys, xs, out):
    """Largest ulp distance of fdlibm's atan2 / hypot from the C library's over the pairs."""
    worst_a = 0
    worst_h = 0
    for i in range(ys.size):
        a = fdlibm.atan2(ys[i], xs[i])
        c = math.atan2(ys[i], xs[i])
        out[i] = a
        worst_a = max(worst_a, abs(np.int64(np.float64(a).view(np.int64)) - np.int64(np.float64(c).view(np.int64))))
        h = fdlibm.hypot(ys[i], xs[i])
        ch = math.hypot(ys[i], xs[i])
        worst_h = max(worst_h, abs(np.int64(np.float64(h).view(np.int64)) - np.int64(np.float64(ch).view(np.int64))))
    return worst_a, worst_h


def test_random_inputs_within_one_ulp_of_the_c_library():
    gen = np.random.default_rng(3)
    n = 200_000
    mag = np.concatenate([gen.uniform(-3000, 3000, (2, n)), 2.0 ** gen.uniform(-1074, 1023, (2, n))], axis=1)
    mag[:, n:] *= gen.choice([-1.0, 1.0], (2, n))
    ys, xs = np.ascontiguousarray(mag[0]), np.ascontiguousarray(mag[1])
    out = np.empty_like(ys)
    worst_a, worst_h = _ulps_against_c(ys, xs, out)
    assert worst_a <= 1 and worst_h <= 1
    assert np.count_nonzero(out != np.arctan2(ys, xs)) > 100  # and they are not the same function


def _scans(name: str):
    """(fdlibm, C library, traced) bearing and distance of every ScannedRobot event with both rows present."""
    trace = json.loads((TRACE_DIR / f"{name}.json").read_text())
    cols = trace["row_columns"]
    rc = cols.index("round") if "round" in cols else None
    names = [r["name"] for r in trace["robots"]]
    rows = [{(r[rc] if rc is not None else 0, r[0]): r for r in robot["rows"]} for robot in trace["robots"]]
    x, y, heading = cols.index("x"), cols.index("y"), cols.index("heading")
    out = []
    for j, robot in enumerate(trace["robots"]):
        for ev in robot["events"]:
            key = (ev.get("round", 0), ev["t"])
            if ev["type"] != "ScannedRobot" or key not in rows[j]:
                continue
            target = rows[names.index(ev["name"])].get(key)
            if target is None:
                continue
            me = rows[j][key]
            dx, dy = target[x] - me[x], target[y] - me[y]  # both after this turn's moves (spec §9.3)
            out.append(
                (
                    (normal_relative_angle(fdlibm.atan2(dx, dy) - me[heading]), fdlibm.hypot(dx, dy)),
                    (normal_relative_angle(math.atan2(dx, dy) - me[heading]), math.hypot(dx, dy)),
                    (ev["bearing"], ev["distance"]),
                )
            )
    return out


@pytest.mark.parametrize("name", ["b_turn_moving", "i_ram_turn_skip", "m_scan_after_move", "f_radar", "h_team"])
def test_trace_scan_bearings_and_distances_bit_for_bit(name):
    scans = _scans(name)
    assert len(scans) >= 7
    for ours, _, traced in scans:
        assert ours == traced
    if name in ("b_turn_moving", "i_ram_turn_skip", "m_scan_after_move"):  # spec §9.3: the C library fails here
        assert any(c != traced for _, c, traced in scans)
