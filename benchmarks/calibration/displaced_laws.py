"""The calibrated law displaced by one standard deviation along each principal
axis of the covariance of its friction constants (mu_s, mu_2, I_0), for the
uncertainty of a prediction (benchmarks/calibration/run.sh, stage 7).

Usage: displaced_laws.py SUMMARY LAW OUTPUT_DIR
SUMMARY: the calibration job's summary.json (standard errors and covariances);
LAW: its calibrated.prm (prm/calibrated/chute_grains.prm); writes
OUTPUT_DIR/law_K_SIGN.prm (K = 0, 1, 2; SIGN = plus, minus), each a copy of
LAW with the three constants c + SIGN sqrt(lambda_K) e_K, e_K and lambda_K
the eigenvectors and eigenvalues of the covariance. A quantity Q of a
prediction then has the standard error sqrt(sum_K ((Q_K+ - Q_K-) / 2)^2)
to first order in the constants (the delta method).
"""
import json
import os
import re
import sys

import numpy as np

summary, law, out = sys.argv[1], sys.argv[2], sys.argv[3]
m = json.load(open(summary))["measures"]
names = ["mu_s", "mu_2", "I_0"]
entries = ["static friction", "limiting friction", "reference inertial number"]
covariance = np.zeros((3, 3))
for j, a in enumerate(names):
    covariance[j, j] = m[a + "_standard_error"] ** 2
    for k in range(j + 1, 3):
        covariance[j, k] = covariance[k, j] = m["covariance_%s_%s" % (a, names[k])]
values, vectors = np.linalg.eigh(covariance)
text = open(law).read()
constants = np.array([float(re.search(r"set %s\s*=\s*(\S+)" % e, text).group(1)) for e in entries])
os.makedirs(out, exist_ok=True)
for k in range(3):
    for sign, label in ((1, "plus"), (-1, "minus")):
        c = constants + sign * np.sqrt(max(values[k], 0.)) * vectors[:, k]
        displaced = text
        for e, v in zip(entries, c):
            displaced = re.sub(r"(set %s\s*=\s*)\S+" % e, lambda x: x.group(1) + repr(float(v)),
                               displaced)
        with open(os.path.join(out, "law_%d_%s.prm" % (k, label)), "w") as f:
            f.write(displaced)
