"""The paper's two example buildings (SAC 9- and 20-story, Ohtori et al. 2004) as shear buildings.

Floor masses, story heights and facade lengths are the SAC benchmark's (REFERENCE §1). No story
stiffness vector is published for these shear models; the profiles here are RECONSTRUCTED (smooth cubic
profiles fitted to the paper's T1..T3 and m_se, REFERENCE §1). ``PaperValues`` keeps the numbers the
paper prints (Table 2 and text) so that tools can put them beside computed values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vfcc.errors import UnknownPresetError

from .building import ShearBuilding


@dataclass(frozen=True)
class PaperValues:
    """Values printed in the paper for one example building (units SI unless the name says otherwise).

    Table 2 prints m_b in "kg" (it is 10^3 kg, I-1) and k_r in "10^6 N/m" (it is N/m^2.65, I-6); the
    values here are converted to SI.
    """

    periods: tuple[float, float, float]  # [s], §5.1.1
    m_se: float  # [kg], Table 2
    k_se: float  # [N/m], Table 2
    mu: float  # [-], Table 2 (1.44 %, 1.01 %)
    m_b: float  # [kg], Table 2 (I-1)
    seismic_drift: float  # Δ_p,s [-], Table 2 "motion criteria" (a prediction, I-5)
    wind_drift: float  # Δ_p,w [-]
    wind_accel: float  # a_p [m/s2] (Table 2 in mg)
    wind_accel_limit_text: float  # a_p in the text §5.2.2 [m/s2] (22.8, 27.3 mg)
    l_c: float  # [m]
    l_r: float  # [m]
    l_cr: float  # [m]
    f: float  # tuning ratio [-]
    k_ce: float  # [N/m]
    xi_c: float  # [-]
    F_cp: float  # Table 2 friction capacity [N] (≈ half of eq. 30, I-4)
    k_r: float  # [N/m^2.65] (I-6)
    drag_coefficient: float  # C_d, §5.2.1
    conventional_connectors_per_floor: int  # §5.1.3
    scale_factors: tuple[float, float, float, float, float, float]  # Table 1, EQ1..EQ6
    blast_xc_max: float  # x_c,max without bumper [m], §5.2.3
    blast_H_r2: float  # [-]
    blast_xr_max: float  # [m]


@dataclass(frozen=True, eq=False)
class BuildingPreset:
    """A named example building with its facade and the paper's published values."""

    name: str
    building: ShearBuilding
    facade_length: float  # [m] cladded facade length per floor
    paper: PaperValues
    description: str


_MG = 9.80665e-3  # 1 milli-g [m/s2]


def _sac9() -> BuildingPreset:
    masses = np.array([1.01e6] + [9.89e5] * 7 + [1.07e6])
    heights = np.array([5.49] + [3.96] * 8)
    stiff = 1e3 * np.array([303899, 287924, 281609, 280335, 279480, 274422, 260542, 233218, 187829])
    building = ShearBuilding(
        floor_masses=masses, story_heights=heights, story_stiffnesses=stiff, damping_ratio=0.02, name="sac9"
    )
    paper = PaperValues(
        periods=(2.27, 0.79, 0.49),
        m_se=4528e3,
        k_se=34408e3,
        mu=0.0144,
        m_b=43.3e3,
        seismic_drift=0.0093,
        wind_drift=0.0015,
        wind_accel=20.3 * _MG,
        wind_accel_limit_text=22.8 * _MG,
        l_c=0.45,
        l_r=0.15,
        l_cr=0.30,
        f=1.29,
        k_ce=822.8e3,
        xi_c=0.33,
        F_cp=27.2e3,
        k_r=4114e6,
        drag_coefficient=1.4,
        conventional_connectors_per_floor=10,
        scale_factors=(1.55, 1.18, 1.56, 0.55, 1.67, 0.89),
        blast_xc_max=0.63,
        blast_H_r2=0.85,
        blast_xr_max=0.065,
    )
    return BuildingPreset(
        name="sac9",
        building=building,
        facade_length=45.75,
        paper=paper,
        description="SAC 9-story benchmark (Ohtori et al. 2004) as a 9-DOF shear building",
    )


def _sac20() -> BuildingPreset:
    masses = np.array([5.6332e5] + [5.5164e5] * 18 + [5.8376e5])
    heights = np.array([5.49] + [3.96] * 19)
    stiff = 1e3 * np.array(
        [
            269210, 276179, 280751, 283068, 283267, 281489, 277873, 272560, 265688, 257397,
            247827, 237118, 225409, 212840, 199550, 185680, 171368, 156755, 141979, 127182,
        ]
    )  # fmt: skip
    building = ShearBuilding(
        floor_masses=masses, story_heights=heights, story_stiffnesses=stiff, damping_ratio=0.02, name="sac20"
    )
    paper = PaperValues(
        periods=(3.78, 1.37, 0.83),
        m_se=5057e3,
        k_se=13971e3,
        mu=0.0101,
        m_b=34.6e3,
        seismic_drift=0.0086,
        wind_drift=0.0027,
        wind_accel=25.8 * _MG,
        wind_accel_limit_text=27.3 * _MG,
        l_c=0.55,
        l_r=0.15,
        l_cr=0.40,
        f=1.94,
        k_ce=529.1e3,
        xi_c=0.80,
        F_cp=34.3e3,
        k_r=2645e6,
        drag_coefficient=1.3,
        conventional_connectors_per_floor=24,
        scale_factors=(3.02, 2.03, 1.75, 0.68, 1.64, 1.22),
        blast_xc_max=0.66,
        blast_H_r2=0.75,
        blast_xr_max=0.062,
    )
    return BuildingPreset(
        name="sac20",
        building=building,
        facade_length=36.6,
        paper=paper,
        description="SAC 20-story benchmark (Ohtori et al. 2004) as a 20-DOF shear building",
    )


_PRESETS = {"sac9": _sac9, "sac20": _sac20}

#: Names accepted by :func:`get_preset`.
PRESET_NAMES: tuple[str, ...] = tuple(_PRESETS)


def get_preset(name: str) -> BuildingPreset:
    """The example building ``name`` (``"sac9"`` or ``"sac20"``)."""
    try:
        factory = _PRESETS[name.lower()]
    except (KeyError, AttributeError):
        raise UnknownPresetError("building preset", str(name), PRESET_NAMES) from None
    return factory()
