"""The flop counter of the benchmarks (bench/flopcount/flopgrind.c, a Valgrind tool): built and
run on a small C program whose operations are known exactly (scalar, packed, divisions and
square roots, fused multiply-adds, a side exit taken half of the time, libm apart)."""

from __future__ import annotations

import platform
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "bench" / "flopcount"))
import flopgrind  # noqa: E402 (bench/flopcount is not a package)

PROGRAM = r"""
#include <emmintrin.h>
#include <math.h>
#include <stdio.h>
#include "flopgrind.h"

int main(int argc, char** argv) {
  (void)argv;
  volatile double a = 1.1, b = 2.2, out = 0.0;
  double s = 0.0;
  FLOPGRIND_START();
  for (int i = 0; i < 1000; ++i) s += a * b;          /* 1000 mul + 1000 add */
  out = s;
  FLOPGRIND_STOP("scalar", 1000);

  __m128d v = _mm_set1_pd(argc), w = _mm_set1_pd(0.5);
  FLOPGRIND_START();
  for (int i = 0; i < 100; ++i) {                     /* 2 lanes each */
    v = _mm_add_pd(v, w);
    __asm__ volatile("" : "+x"(v));
  }
  FLOPGRIND_STOP("packed", 100);
  out = _mm_cvtsd_f64(v);

  double x = 2.0 + argc;
  FLOPGRIND_START();
  for (int i = 0; i < 10; ++i) {
    x = sqrt(x) / a;                                  /* 1 sqrt + 1 div */
    __asm__ volatile("" : "+x"(x));
  }
  FLOPGRIND_STOP("divsqrt", 10);
  out = x;

  /* a data-dependent branch: the counts of a superblock's segments before and after a side
     exit must only be added when the segment runs */
  double y = 0.0;
  FLOPGRIND_START();
  for (int i = 0; i < 100; ++i) {
    if (i & 1) y = y * a;                              /* 50 mul */
    else y = y + b;                                    /* 50 add */
    __asm__ volatile("" : "+x"(y));
  }
  FLOPGRIND_STOP("branch", 100);
  out = y;

#if defined(__x86_64__)
  if (__builtin_cpu_supports("fma")) {
    double z = 0.5, c = 0.999, d = 1e-3;
    FLOPGRIND_START();
    for (int i = 0; i < 100; ++i)                      /* 100 FMA = 200 flops */
      __asm__ volatile("vfmadd213sd %[d], %[c], %[z]" : [z] "+x"(z) : [c] "x"(c), [d] "x"(d));
    FLOPGRIND_STOP("fma", 100);
    out = z;
  }
#endif

  double t = 0.0;
  FLOPGRIND_START();
  for (int i = 0; i < 10; ++i) {
    t += sin(a + i);                                   /* 2 adds here, the rest in libm */
    __asm__ volatile("" : "+x"(t));
  }
  FLOPGRIND_STOP("libm", 10);
  out = t;
  printf("%g\n", out);
  return 0;
}
"""


@pytest.fixture(scope="module")
def counts(tmp_path_factory: pytest.TempPathFactory) -> dict:
    if shutil.which("valgrind") is None:
        pytest.fail("valgrind is not installed: scripts/test.sh installs it (apt-get)")
    if platform.machine() not in flopgrind.PLATFORMS:
        pytest.skip(f"no flopgrind build for {platform.machine()}")
    work = tmp_path_factory.mktemp("flopgrind")
    lib_dir = flopgrind.build_tool(work)
    src = work / "probe.c"
    src.write_text(PROGRAM)
    exe = work / "probe"
    cc = shutil.which("cc") or "gcc"
    subprocess.run(
        [cc, "-O1", f"-I{REPO / 'bench' / 'flopcount'}", str(src), "-o", str(exe), "-lm"],
        check=True,
    )
    env_cmd = ["valgrind", "--tool=flopgrind", str(exe)]
    done = subprocess.run(
        env_cmd,
        capture_output=True,
        text=True,
        check=True,
        env={"VALGRIND_LIB": str(lib_dir), "PATH": "/usr/bin:/bin"},
    )
    return flopgrind.parse(done.stderr)


def test_scalar_multiply_adds(counts: dict) -> None:
    c = counts["scalar"]["program"]
    assert (c["mul"], c["add"], c["flops"]) == (1.0, 1.0, 2.0)


def test_packed_adds_count_each_lane(counts: dict) -> None:
    c = counts["packed"]["program"]
    assert (c["add"], c["flops"]) == (2.0, 2.0)


def test_division_and_square_root(counts: dict) -> None:
    c = counts["divsqrt"]["program"]
    assert (c["div"], c["sqrt"], c["flops"]) == (1.0, 1.0, 2.0)


def test_only_the_branch_taken_is_counted(counts: dict) -> None:
    c = counts["branch"]["program"]
    assert (c["mul"], c["add"], c["flops"]) == (0.5, 0.5, 1.0)


def test_fused_multiply_add_is_two_flops(counts: dict) -> None:
    if "fma" not in counts:
        pytest.skip("this CPU has no FMA: the region is not run")
    c = counts["fma"]["program"]
    assert (c["fma"], c["flops"]) == (1.0, 2.0)


def test_libm_is_counted_apart(counts: dict) -> None:
    c = counts["libm"]
    assert c["program"]["flops"] == 2.0  # a + i and t += ...
    assert c["libm"]["flops"] > 10.0  # sin's polynomial
    assert counts["scalar"]["libm"]["flops"] == 0.0


def test_parse_ignores_other_lines() -> None:
    text = (
        "==1== Command: x\n"
        "==1== flopgrind: region=k@m set=program iterations=4 flops=8 add=4 mul=4 div=0 "
        "sqrt=0 fma=0 minmax=2\n"
        "==1== flopgrind: region=whole-program set=program iterations=1 flops=9 add=5 mul=4 "
        "div=0 sqrt=0 fma=0 minmax=0\n"
    )
    parsed = flopgrind.parse(text)
    assert list(parsed) == ["k@m"]
    assert parsed["k@m"]["program"] == {
        "flops": 2.0,
        "add": 1.0,
        "mul": 1.0,
        "div": 0.0,
        "sqrt": 0.0,
        "fma": 0.0,
        "minmax": 0.5,
    }
