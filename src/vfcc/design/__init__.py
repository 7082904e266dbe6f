"""Motion-based design of the VFCC (paper §3.2, §4, §5.2).

- :mod:`.transfer`: nondimensional transfer functions, eqs. 21–26.
- :mod:`.response`: the reduced model and the wind/seismic peak responses (response factors).
- :mod:`.blast`: sign-corrected blast closed forms, eqs. 11–19.
- :mod:`.procedure`: the multi-hazard MBD loop (Figure 4) → :class:`Design`.
- :mod:`.events`: design events from :mod:`vfcc.hazards`; :func:`paper_design`, :func:`building_design`.
- :mod:`.figures`: Figures 6 and 7.
"""

from __future__ import annotations

from .blast import BlastNodeResponse, blast_node_response, rubber_equivalent_stiffness
from .events import blast_event, building_design, paper_design, seismic_event, wind_event
from .procedure import (
    BlastEvent,
    Check,
    Design,
    DesignOptions,
    IterationStep,
    Objectives,
    SeismicEvent,
    Sweep,
    WindEvent,
    comfort_acceleration_limit,
    damping_ratio_eq29,
    friction_capacity_eq30,
    motion_based_design,
)
from .response import (
    ReducedModel,
    SeismicResponse,
    WindResponse,
    davenport_peak_factor,
    seismic_response,
    vanmarcke_peak_factor_moments,
    wind_response,
)
from .transfer import TransferParameters, h_aw, h_cs, h_cw, h_ss, h_sw, modal_factors, wind_cladding_gains

__all__ = [
    "BlastEvent",
    "BlastNodeResponse",
    "Check",
    "Design",
    "DesignOptions",
    "IterationStep",
    "Objectives",
    "ReducedModel",
    "SeismicEvent",
    "SeismicResponse",
    "Sweep",
    "TransferParameters",
    "WindEvent",
    "WindResponse",
    "blast_event",
    "blast_node_response",
    "building_design",
    "comfort_acceleration_limit",
    "damping_ratio_eq29",
    "davenport_peak_factor",
    "friction_capacity_eq30",
    "h_aw",
    "h_cs",
    "h_cw",
    "h_ss",
    "h_sw",
    "modal_factors",
    "motion_based_design",
    "paper_design",
    "rubber_equivalent_stiffness",
    "seismic_event",
    "seismic_response",
    "vanmarcke_peak_factor_moments",
    "wind_cladding_gains",
    "wind_event",
    "wind_response",
]
