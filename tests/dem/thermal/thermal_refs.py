"""Independent reference formulas for the thermal tests (not the package code)."""


def hertz_conductance(force, r_e, mat, form="standard"):
    """Independent Eq. (14): h = 2 k (3 F r_e / 4 E_e)^(1/3), identical spheres."""
    nu = mat.poisson_ratio
    factor = (1 - nu * nu) if form == "standard" else (1 - nu)
    e_e = mat.youngs_modulus / (2 * factor)
    return 2 * mat.conductivity * (3 * force * r_e / (4 * e_e)) ** (1 / 3)


def bahrami_resistance(force, k, c1, c2, eta, s):
    """Independent Eq. (16)."""
    hstar = c1 * ((eta / 1e-6) / s) ** c2
    return 0.565 * hstar * (eta / s) / (k * force)

