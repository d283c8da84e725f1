"""Validation of fcrm.spatial's coupled modes against an independent 3D finite-element model.

A validation script beside the tests, not part of the library (docs/spatial.md). Run
`.venv/bin/python validation/spatial_fe.py [--quick]`; it prints the markdown tables.
tests/test_spatial.py loads it by file path (validation/load.py).

The FE model is written here from the textbook frame element, sharing nothing with
fcrm.spatial but the configuration's section properties:

* 12-DOF 3D Euler-Bernoulli frame elements along x, nodal (u, v, w, theta_x, theta_y,
  theta_z) with theta_z = v' and theta_y = -w': cubic Hermite bending in both planes with the
  consistent mass (no section rotary inertia, as in the analytic model), linear St Venant
  torsion GJ with the consistent polar mass rho I_p;
* the payload a rigid body at the tip node, its 6 x 6 mass matrix T^T diag(m, m, m, I_xx, I_yy,
  I_zz) T with u_c = u + phi x r, r = (0, e_y, e_z) (the generic rigid-body transformation);
* the axial DOFs constrained (the analytic arm is inextensible: its axial modes are far
  stiffer), the clamp's six removed; `scipy.linalg.eigh` of the assembled K, M.

Convergence: torsion converges as h^2, bending (Hermite, consistent mass) as h^4, so meshes of
n, 2n and 4n elements give a Richardson estimate with the observed order; its distance from
the finest mesh is the stated error.
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.linalg import eigh

from fcrm.config import Config, load_config


def element_matrices(length: float, ea: float, ei_y_dir: float, ei_z_dir: float, gj: float,
                     rho_a: float, rho_ip: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass (12 x 12) of one frame element of length `length` [m].

    `ei_y_dir`: the stiffness of bending along y (v, theta_z); `ei_z_dir`: along z (w,
    theta_y). DOFs per node (u, v, w, theta_x, theta_y, theta_z)."""
    h = length
    k = np.zeros((12, 12))
    m = np.zeros((12, 12))
    kb = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h**3
    mb = np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                   [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]
                  ) * h / 420.0
    flip = np.diag([1.0, -1.0, 1.0, -1.0])  # theta_y = -w'
    for idx, ei, s in (([1, 5, 7, 11], ei_y_dir, np.eye(4)), ([2, 4, 8, 10], ei_z_dir, flip)):
        k[np.ix_(idx, idx)] += ei * s @ kb @ s
        m[np.ix_(idx, idx)] += rho_a * s @ mb @ s
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]]) / h
    rod = np.array([[2.0, 1.0], [1.0, 2.0]]) * h / 6.0
    for idx, stiff, mass in (([0, 6], ea, rho_a), ([3, 9], gj, rho_ip)):
        k[np.ix_(idx, idx)] += stiff * bar
        m[np.ix_(idx, idx)] += mass * rod
    return k, m


def payload_mass(config: Config) -> np.ndarray:
    """6 x 6 mass matrix of the rigid payload at the tip node (u, v, w, theta_x, y, z)."""
    p = config.payload
    r = np.array([0.0, p.offset_y, p.offset_z])
    cross = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    t = np.block([[np.eye(3), -cross], [np.zeros((3, 3)), np.eye(3)]])
    body = np.diag([p.mass, p.mass, p.mass, p.inertia_xx, p.inertia_yy, p.inertia_zz])
    return t.T @ body @ t


def fe_modes(config: Config, elements: int, count: int, twist: bool = True
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Natural frequencies [rad/s] and nodal shapes of the FE arm.

    Returns omega (count,), the node stations x (elements + 1,) [m] and the shapes
    (count, 3, elements + 1): v, w [m], theta_x [rad], mass-normalised (kg^-1/2)."""
    beam = config.beam
    props = beam.properties()
    e, rho, g = beam.youngs_modulus, beam.density, beam.shear_modulus
    a, i_in, i_out = props["area"], props["second_moment"], props["second_moment_out_of_plane"]
    h = beam.length / elements
    # bending along y (v) bends about z: E times the out-of-plane second moment
    ke, me = element_matrices(h, e * a, e * i_out, e * i_in, g * props["torsion_constant"],
                              rho * a, rho * (i_in + i_out))
    n = 6 * (elements + 1)
    k, m = np.zeros((n, n)), np.zeros((n, n))
    for el in range(elements):
        sl = slice(6 * el, 6 * el + 12)
        k[sl, sl] += ke
        m[sl, sl] += me
    m[-6:, -6:] += payload_mass(config)
    free = [i for i in range(6, n) if i % 6 != 0 and (twist or i % 6 != 3)]
    w2, vec = eigh(k[np.ix_(free, free)], m[np.ix_(free, free)], subset_by_index=[0, count - 1])
    full = np.zeros((count, n))
    full[:, free] = vec.T
    shapes = np.stack([full[:, 1::6], full[:, 2::6], full[:, 3::6]], axis=1)
    return np.sqrt(w2), np.linspace(0.0, beam.length, elements + 1), shapes


def converged(config: Config, count: int, elements: int = 16, twist: bool = True
              ) -> dict[str, np.ndarray]:
    """FE frequencies on n, 2n, 4n elements and their Richardson estimate [rad/s].

    Returns the meshes' omegas (3, count), the observed order p (count,), the estimate
    (count,) and the error estimate |estimate - finest| / estimate (count,)."""
    omegas = np.array([fe_modes(config, elements * 2**j, count, twist)[0] for j in range(3)])
    d1, d2 = omegas[0] - omegas[1], omegas[1] - omegas[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(np.abs(d2) > 1e-14 * omegas[2], np.log2(np.abs(d1 / d2)), 4.0)
    p = np.clip(np.nan_to_num(p, nan=4.0), 1.0, 6.0)
    est = omegas[2] - d2 / (2.0**p - 1.0)
    return {"omegas": omegas, "order": p, "estimate": est,
            "error": np.abs(est - omegas[2]) / est}


def case(quick: bool = False) -> Config:
    """The validation arm: an aluminium 30 x 20 x 2 mm tube, 0.5 m, a 0.3 kg offset payload."""
    return load_config(overrides={
        "model.planes": 2, "model.twist": True, "beam.length": 0.5,
        "beam.material": "aluminium_6061", "beam.section": "rect_tube", "beam.width": 0.03,
        "beam.height": 0.02, "beam.wall": 0.002, "payload.mass": 0.3,
        "payload.offset_y": 0.025, "payload.offset_z": 0.015, "payload.inertia_xx": 2e-4,
        "payload.inertia_yy": 1.5e-4, "payload.inertia_zz": 1e-4})


def main(argv: list[str]) -> None:
    from fcrm.spatial import spatial_modes

    quick = "--quick" in argv
    cfg = case()
    count = 6 if quick else 10
    res = spatial_modes(cfg, count)
    fe = converged(cfg, count, elements=8 if quick else 16)
    print("| mode | kind | analytic [Hz] | FE Richardson [Hz] | FE error est. | difference |")
    print("|---:|---|---:|---:|---:|---:|")
    for k in range(count):
        fa, ff = res.frequencies_hz[k], fe["estimate"][k] / (2 * np.pi)
        print(f"| {k + 1} | {res.kinds[k]} | {fa:.6f} | {ff:.6f} | {fe['error'][k]:.1e} | "
              f"{(fa - ff) / ff:+.1e} |")


if __name__ == "__main__":
    main(sys.argv[1:])
