"""fountain-sweep SWEEP.yaml [--out DIR] [--scheduler ADDRESS] [--workers N]
[--threads-per-run N] [--dry-run]

Exit status: 0 every variant finished; 1 some failed (named on stderr) or
the run could not start; 2 a mistake in the sweep file (nothing run);
64 a usage error."""

import argparse
import sys

EXIT_FAILED, EXIT_SWEEP, EXIT_USAGE = 1, 2, 64


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(EXIT_USAGE)


def _positive(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {n}")
    return n


def main(argv=None):
    p = _Parser(prog="fountain-sweep", description="Run a parameter sweep of a Fountain scene on Dask.")
    p.add_argument("sweep", help="sweep file (YAML, see docs/sweeps.md)")
    p.add_argument("--out", help="output folder (default: out/<sweep file name>)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    p.add_argument("--workers", type=_positive, help="LocalCluster workers (default: cores / threads per run)")
    p.add_argument("--threads-per-run", type=_positive, default=1, help="engine threads per variant (default 1)")
    p.add_argument("--dry-run", action="store_true", help="check the sweep and list its variants; run nothing")
    a = p.parse_args(argv)
    if a.scheduler and a.workers:
        p.error("--workers sizes the LocalCluster; with --scheduler the cluster has its own workers")

    from .runner import run
    from .spec import SweepError

    try:
        rows = run(a.sweep, out=a.out, scheduler=a.scheduler, workers=a.workers, threads_per_run=a.threads_per_run,
                   dry_run=a.dry_run)
    except SweepError as e:
        sys.stderr.write(f"{e}\n")
        return EXIT_SWEEP
    except (OSError, TimeoutError) as e:
        sys.stderr.write(f"fountain-sweep: error: {e}\n")
        return EXIT_FAILED
    failed = [r for r in rows if r["status"] != "ok"]
    for r in failed:
        sys.stderr.write(f"fountain-sweep: {r['variant']} failed: {r['error']}\n")
    return EXIT_FAILED if failed else 0
