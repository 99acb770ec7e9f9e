"""An independent check of the job 'plane shear stability': the same
linearization written from model.md alone (the dissipation form by hand,
the density as the unknown instead of the pressure, numpy's eigenvalues),
compared with the job's growth_rates.csv on every 7th |k| and 15th angle.
Prints a CSV: law, points compared, largest relative difference (relative
to max(|rate|, 1)). Usage: check.py EQUILIBRIUM.csv FLUCTUATION.csv"""
import csv
import sys

import numpy as np

a, mu, Te, rho0, rhos, rho, gam = 0.05, 0.5, 1.0, 0.64, 1.0, 0.3, 10.0
kappa, relaxation = 0.01, 2.0


def dev(L):
    S = np.zeros((3, 3), complex)
    S[:2, :2] = 0.5 * (L + L.T)
    return S - np.trace(S) / 3 * np.eye(3)


def form(X, Y):
    """3/10 E:E' + r r' + a^2/10 (curl w . curl w' + 3 grad w : grad w'), plane."""
    (LX, wX, gX), (LY, wY, gY) = X, Y
    rX = 0.5 * (LX[1, 0] - LX[0, 1]) - wX
    rY = 0.5 * (LY[1, 0] - LY[0, 1]) - wY
    return 0.3 * np.sum(dev(LX) * dev(LY)) + rX * rY + 0.4 * a * a * np.dot(gX, gY)


def unit(n, k):
    """The plane wave of unit amplitude of u (0), v (1) or the spin (2)."""
    if n < 2:
        v = np.zeros(2, complex)
        v[n] = 1
        return (np.outer(v, 1j * k), 0.0, np.zeros(2, complex))
    return (np.zeros((2, 2), complex), 1.0, 1j * k)


base = (np.array([[0, gam], [0, 0]], complex), -gam / 2, np.zeros(2, complex))
om2 = form(base, base).real
occ = (rho / rhos) ** (1 / 3)
crowd = rho0 * rho / (rho0 - rho)
dlog = 1 / rho + 1 / (rho0 - rho)


def growth(k, fluctuation):
    """Largest Re lambda of lambda M x = -A x, x = (u, v, w, rho[, eps])."""
    if fluctuation:
        eps = Te * a * a / 5 * om2
        p = 2 * crowd * eps
        p_rho, p_eps, p_om = p * dlog, 2 * crowd, 0.0
        chi = np.sqrt(6) * mu * occ * p / np.sqrt(om2)
        chi_om, chi_eps = -chi / (2 * om2), np.sqrt(6) * mu * occ * p_eps / np.sqrt(om2)
    else:
        C = 2 * np.sqrt(6) / 5 * Te * mu * a * a * occ * crowd
        chi, chi_om, chi_eps = C * np.sqrt(om2), C / (2 * np.sqrt(om2)), 0.0
        p_om = 0.4 * Te * a * a * crowd
        p = p_om * om2
        p_rho, p_eps = p * dlog, 0.0
    chi_rho = chi * (dlog + 1 / (3 * rho))
    n = 5 if fluctuation else 4
    A = np.zeros((n, n), complex)
    M = np.diag([rho, rho, 0.4 * a * a * rho, 1.0, rho][:n])
    for m in range(3):
        Y = unit(m, -k)
        div_Y = -1j * k[m] if m < 2 else 0
        g_Y = form(base, Y)
        for j in range(3):
            X = unit(j, k)
            g_X = form(base, X)
            # the stress: chi B + 2 chi_om g g, and -p div with p(omega^2, rho, eps)
            A[m, j] = chi * form(X, Y) + 2 * chi_om * g_X * g_Y - 2 * p_om * g_X * div_Y
        A[m, 3] = chi_rho * g_Y - p_rho * div_Y
        if fluctuation:
            A[m, 4] = chi_eps * g_Y - p_eps * div_Y
    A[0, 1] += rho * gam  # rho (v . grad) v of the base shear
    A[3, 0], A[3, 1] = rho * 1j * k[0], rho * 1j * k[1]
    if fluctuation:
        for j in range(3):
            X = unit(j, k)
            A[4, j] = (p * 1j * k[j] if j < 2 else 0) - rho * relaxation * Te * a * a / 5 * 2 * form(base, X)
        A[4, 4] = kappa * (k @ k) + rho * relaxation
    return np.max(np.linalg.eigvals(np.linalg.solve(M, -A)).real)


print("law,points,largest_relative_difference")
for path, fluctuation in ((sys.argv[1], False), (sys.argv[2], True)):
    rows = list(csv.DictReader(open(path)))
    ks = sorted({float(r["wave_number"]) for r in rows})[::7]
    worst, count = 0.0, 0
    for r in rows:
        K, angle = float(r["wave_number"]), float(r["angle_deg"])
        if K not in ks or round(angle * 2) % 30:
            continue
        t = np.radians(angle)
        mine = growth(K * np.array([np.cos(t), np.sin(t)]), fluctuation)
        theirs = float(r["growth_rate"])
        worst = max(worst, abs(mine - theirs) / max(abs(theirs), 1.0))
        count += 1
    print(("fluctuation energy" if fluctuation else "local equilibrium") + f",{count},{worst:.3e}")
