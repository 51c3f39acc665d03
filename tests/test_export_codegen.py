"""``adaug codegen``: the plain C controller, compiled with gcc and fed a recorded run.

The measured outputs and commands of a native closed-loop run (truth plant, RK4) go into the
C ``step`` one sample at a time; its ``u`` must be the ``u`` of the run (to 1e-9: the same
CasADi expressions, compiled separately). Also: no heap allocation (no malloc/calloc/free
symbol in the object), NaN input rejected with the state kept, ``reset`` starts over.
"""

import subprocess

import numpy as np
import pytest
from numpy.testing import assert_allclose

from adaug.export.c_code import write_controller_code
from adaug.paper.exports import case_controller_code, case_loop
from adaug.sim import Simulator, find_compiler

CASE = "cart-pendulum"
P = "adaug_cart_pendulum"

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler")

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <math.h>
#include <time.h>
#include "adaug_cart_pendulum.h"

int main(int argc, char **argv) {
    adaug_cart_pendulum_t s;
    double y[ADAUG_CART_PENDULUM_NY], yc, u, bad[ADAUG_CART_PENDULUM_NY], c_before;
    double y_first[ADAUG_CART_PENDULUM_NY], yc_first = 0.0;
    int n, k, i, rc, reps = 0;
    FILE *in = fopen(argv[1], "r");
    if (argc > 2) sscanf(argv[2], "%d", &reps);
    adaug_cart_pendulum_init(&s);
    if (fscanf(in, "%d", &n) != 1) return 3;
    for (k = 0; k < n; k++) {
        for (i = 0; i < ADAUG_CART_PENDULUM_NY; i++) fscanf(in, "%lf", &y[i]);
        fscanf(in, "%lf", &yc);
        if (k == 0) {
            for (i = 0; i < ADAUG_CART_PENDULUM_NY; i++) y_first[i] = y[i];
            yc_first = yc;
        }
        rc = adaug_cart_pendulum_step(&s, y, yc, &u);
        if (rc != 0) return 10 + rc;
        printf("%.17g\n", u);
    }
    /* NaN in: rejected, state and u untouched */
    for (i = 0; i < ADAUG_CART_PENDULUM_NY; i++) bad[i] = y[i];
    bad[0] = NAN;
    c_before = s.c[ADAUG_CART_PENDULUM_NC - 1];
    u = 123.0;
    rc = adaug_cart_pendulum_step(&s, bad, yc, &u);
    printf("nan %d %g %d\n", rc, u, s.c[ADAUG_CART_PENDULUM_NC - 1] == c_before);
    /* reset: the first sample again */
    adaug_cart_pendulum_reset(&s);
    adaug_cart_pendulum_step(&s, y_first, yc_first, &u);
    printf("reset %.17g %lu\n", u, s.samples);
    if (reps > 0) {
        struct timespec t0, t1;
        double acc = 0.0;
        adaug_cart_pendulum_reset(&s);
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < reps; k++) {
            /* a bounded measurement without a plant would let the weights drift to huge
               values (and exp() to its slow overflow path): restart every 1000 samples */
            if (k % 1000 == 0) adaug_cart_pendulum_reset(&s);
            y[0] = 1e-3 * sin(1e-2 * k);
            adaug_cart_pendulum_step(&s, y, 0.0, &u);
            acc += u;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        printf("ns_per_step %.1f %g\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec -
               t0.tv_nsec)) / reps, acc);
    }
    return 0;
}
"""


def _run(cmd):
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("codegen")
    code = case_controller_code(CASE)
    paths = write_controller_code(code, folder)
    (folder / "main.c").write_text(HARNESS)
    cc = find_compiler()
    obj = folder / f"{P}.o"
    _run([cc, "-O2", "-std=c99", "-c", str(folder / f"{P}.c"), "-o", str(obj)])
    exe = folder / "harness"
    _run([cc, "-O2", "-std=c99", f"-I{folder}", str(folder / "main.c"), str(obj), "-o", str(exe),
          "-lm"])
    return code, paths, folder, obj, exe


def test_writes_the_named_files_with_init_step_reset(built):
    code, paths, folder, _, _ = built
    assert sorted(p.name for p in paths) == ["README.md", f"{P}.c", f"{P}.h"]
    header = (folder / f"{P}.h").read_text()
    for name in ("init", "step", "reset"):
        assert f"{P}_{name}(" in header
    assert f"#define {P.upper()}_NC {code.n_c}" in header
    assert f"{P}_step(&ctl, y, y_c, &u)" in (folder / "README.md").read_text()
    assert code.output_names == ("x", "theta")


def test_the_object_allocates_nothing_on_the_heap(built):
    obj = built[3]
    undefined = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True,
                               check=True).stdout.split()
    assert not {"malloc", "calloc", "realloc", "free"} & set(undefined)


@pytest.mark.slow  # compiles the controller
def test_c_step_reproduces_u_of_the_python_simulation(built, tmp_path):
    *_, exe = built
    sc, loop = case_loop(CASE)
    nn = sc.design.nn
    n = 1500
    k = np.arange(n)
    y_c = 0.08 * (((k * sc.T) % 0.6) < 0.3)
    w = np.column_stack([y_c, np.ones(n), np.tile([nn.gamma_M, nn.gamma_N, nn.k], (n, 1))])
    d = 0.3 * np.sin(2 * np.pi * 2 * k * sc.T)
    res = Simulator(loop, chunk=500, cache=tmp_path).run(
        np.zeros(loop.n_x), c0=sc.initial_state(), n_samples=n, y_c=w, d=d)
    _, s = res
    rows = np.column_stack([s["y"], y_c])
    data = tmp_path / "meas.txt"
    data.write_text(f"{n}\n" + "\n".join(" ".join(f"{v:.17g}" for v in r) for r in rows))
    out = subprocess.run([str(exe), str(data)], capture_output=True, text=True, check=True)
    lines = out.stdout.splitlines()
    u = np.array([float(v) for v in lines[:n]])
    print(f"C step vs Python: max |du| = {np.max(np.abs(u - s['u'])):.3g} V")
    assert_allclose(u, s["u"], rtol=0, atol=1e-9)
    assert np.ptp(s["u_ad"]) > 1e-4
    rc, u_after, kept = lines[n].split()[1:]
    assert (rc, float(u_after), kept) == ("1", 123.0, "1")  # NaN rejected, state kept
    _, u_reset, count = lines[n + 1].split()
    assert float(u_reset) == u[0] and count == "1"  # reset starts over


def test_c_step_time_per_sample(built, tmp_path):
    """A timing loop (recorded for the report; only a loose bound is checked)."""
    *_, exe = built
    data = tmp_path / "empty.txt"
    data.write_text("0\n")
    out = subprocess.run([str(exe), str(data), "100000"], capture_output=True, text=True,
                         check=True).stdout
    ns = float(out.split("ns_per_step")[1].split()[0])
    print(f"C step: {ns:.0f} ns per sample")
    assert ns < 0.1 * 1e9 * 1e-3  # far below the 1 ms sample time


def test_unknown_case_is_refused():
    from adaug.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="unknown design case"):
        case_controller_code("pendulum")
