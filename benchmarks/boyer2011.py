"""Boyer, Guazzelli and Pouliquen's (2011) fits of their dense-suspension
experiments, mu(J) = mu_1 + (mu_2 - mu_1) / (1 + J_0 / J) + J + 5/2 phi_c
J^(1/2) and phi(J) = phi_c / (1 + J^(1/2)), with mu_1 = 0.32, mu_2 = 0.7,
J_0 = 0.005, phi_c = 0.585: the curves the suspension benchmarks plot."""
import math

MU_1, MU_2, J_0, PHI_C = 0.32, 0.7, 0.005, 0.585


def friction(j):
    """mu(J) of Boyer et al. (2011)."""
    return MU_1 + (MU_2 - MU_1) / (1 + J_0 / j) + j + 2.5 * PHI_C * math.sqrt(j)


def solid_fraction(j):
    """phi(J) of Boyer et al. (2011)."""
    return PHI_C / (1 + math.sqrt(j))
