"""The peak resident memory of a child process, for the benchmarks that
compare this module with another code (grains_vs_lammps, sdpd_throughput)."""
import subprocess
import sys


def peak_rss_mb(command, log):
    """Runs command in a child (its own python), its output into the file
    log, and returns its peak RSS in MB."""
    probe = (
        "import resource, subprocess, sys\n"
        "with open(sys.argv[1], 'w') as log:\n"
        "    code = subprocess.call(sys.argv[2:], stdout=log, stderr=subprocess.STDOUT)\n"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.)\n"
        "sys.exit(code)\n")
    result = subprocess.run([sys.executable, "-c", probe, log] + command,
                            capture_output=True, text=True, check=True)
    return float(result.stdout.strip())
