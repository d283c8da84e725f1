"""What Ju et al. (2017) state, as data: parameters, Table 1 (ANSYS), figure settings."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcrm.config import Config, load_config

#: Table 1 of the paper: FE (ANSYS) frequencies [Hz] of modes 1-3 per payload [kg].
TABLE1_HZ: dict[float, tuple[float, float, float]] = {
    0.0: (7.080, 44.443, 124.638),
    0.05: (3.479, 33.199, 103.314),
    0.1: (2.619, 32.234, 102.176),
}
PAYLOADS_KG = (0.0, 0.05, 0.1)
FIGURE_A0_M_S2 = 1.5  # Figs. 4a, 5a
DIMENSIONLESS_DAMPING = 0.1  # "the linear viscous damping ... is defined as 0.1" (Sect. 4)


@dataclass(frozen=True)
class Table1Row:
    """One payload: analytic, FE and paper frequencies [Hz], deviations [-], fitted payload.

    Returned by `table1_comparison`.

    Parameters
    ----------
    payload_kg : float
        The paper's payload m_t [kg].
    analytic_hz : tuple of float
        Frequencies of modes 1-3 by fcrm.modal [Hz].
    fem_hz : tuple of float
        Frequencies of modes 1-3 by fcrm.fem [Hz].
    paper_hz : tuple of float
        The paper's Table 1 (ANSYS) frequencies [Hz].
    deviation : tuple of float
        Relative deviation analytic / paper - 1 [-].
    identified_payload_kg : float
        The payload [kg] that `identify_payload` fits to the paper's row.
    identified_residuals : tuple of float
        Relative residuals of that fit [-].

    Examples
    --------
    >>> from fcrm.paper import Table1Row
    >>> row = Table1Row(0.0, (7.086,), (7.086,), (7.080,), (0.0009,), 0.0, (0.0009,))
    >>> row.paper_hz
    (7.08,)
    """

    payload_kg: float
    analytic_hz: tuple[float, ...]
    fem_hz: tuple[float, ...]
    paper_hz: tuple[float, ...]
    deviation: tuple[float, ...]  # analytic / paper - 1
    identified_payload_kg: float
    identified_residuals: tuple[float, ...]


def table1_comparison(config: Config | None = None, elements: int = 40) -> list[Table1Row]:
    """Recompute Table 1: analytic and FE frequencies beside the paper's.

    Also fits, with `identify_payload`, the payload to each of the paper's rows.

    Parameters
    ----------
    config : Config, optional
        The arm (default: the paper's); its payload is replaced by 0, 0.05 and 0.1 kg.
    elements : int, default 40
        Number of finite elements for the FE column.

    Returns
    -------
    list of Table1Row
        One row per payload 0, 0.05, 0.1 kg: frequencies [Hz], deviations [-], fitted
        payload [kg].

    Examples
    --------
    >>> from fcrm.paper import table1_comparison
    >>> rows = table1_comparison(elements=4)  # about 3 s: three payload fits
    >>> print(f"bare arm, mode 1: {rows[0].analytic_hz[0]:.3f} Hz (paper {rows[0].paper_hz[0]})")
    bare arm, mode 1: 7.086 Hz (paper 7.08)
    """
    from fcrm.fem import fem_modes
    from fcrm.identify import identify_payload
    from fcrm.modal import modal_analysis

    base = load_config() if config is None else config
    rows = []
    for mt, paper in TABLE1_HZ.items():
        cfg = base.with_overrides({"payload.mass": mt})
        a = modal_analysis(cfg, 3).frequencies_hz
        f = fem_modes(cfg, elements=elements, modes=3).frequencies_hz
        ident = identify_payload(base, list(paper))
        rows.append(Table1Row(mt, tuple(a), tuple(f), paper, tuple(a / np.array(paper) - 1),
                              ident.mass, ident.residuals))
    return rows
