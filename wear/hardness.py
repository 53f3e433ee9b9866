"""Hardness conversion: Rockwell C to Vickers, and Vickers to Pa.

Archard's law (Eq. 2) needs the hardness as a pressure. The paper gives only
"HRC20" (Table 2). The conversion uses ASTM E140 (Standard Hardness Conversion
Tables for Metals), Table 1, non-austenitic steels: HRC -> HV (HV 10 kgf), as
reproduced in the usual conversion charts. HV is in kgf/mm^2, so
H_v [Pa] = HV * 9.80665e6.

HRC 20 -> HV 238 -> 2.334e9 Pa, the case default ``wear.hardness_pa = 2.33e9``.
Note: Q235A as rolled is softer (about HB 120, below the HRC scale); the paper's
HRC 20 is kept because it is what the paper states (see docs/wear-model.md).
"""

from __future__ import annotations

import numpy as np

from .params import InputError

#: kgf/mm^2 -> Pa
KGF_PER_MM2_PA = 9.80665e6

#: ASTM E140 Table 1 (non-austenitic steels): Rockwell C -> Vickers HV.
HRC_TO_HV: dict[int, float] = {
    20: 238,
    21: 243,
    22: 248,
    23: 254,
    24: 260,
    25: 266,
    26: 272,
    27: 279,
    28: 286,
    29: 294,
    30: 302,
    31: 310,
    32: 318,
    33: 327,
    34: 336,
    35: 345,
    36: 354,
    37: 363,
    38: 372,
    39: 382,
    40: 392,
    41: 402,
    42: 412,
    43: 423,
    44: 434,
    45: 446,
    46: 458,
    47: 471,
    48: 484,
    49: 498,
    50: 513,
    51: 528,
    52: 544,
    53: 560,
    54: 577,
    55: 595,
    56: 613,
    57: 633,
    58: 653,
    59: 674,
    60: 697,
    61: 720,
    62: 746,
    63: 772,
    64: 800,
    65: 832,
    66: 865,
    67: 900,
    68: 940,
}


def hrc_to_hv(hrc: float) -> float:
    """Vickers number for a Rockwell C value (ASTM E140, linear in between)."""
    keys = np.array(sorted(HRC_TO_HV), dtype=float)
    if not (keys[0] <= hrc <= keys[-1]):
        raise InputError(f"hardness HRC = {hrc!r}: allowed [{keys[0]:g}, {keys[-1]:g}] (ASTM E140 Table 1)")
    vals = np.array([HRC_TO_HV[int(k)] for k in keys], dtype=float)
    return float(np.interp(hrc, keys, vals))


def hv_to_pa(hv: float) -> float:
    """Vickers number (kgf/mm^2) -> Pa."""
    return float(hv) * KGF_PER_MM2_PA


def hrc_to_pa(hrc: float) -> float:
    """Rockwell C -> Vickers hardness in Pa. ``hrc_to_pa(20)`` = 2.334e9."""
    return hv_to_pa(hrc_to_hv(hrc))
