"""The Python tests' GPU, by the rule of the Rust tests (tests/common/gpu.rs): the software
adapter unless SCREWBATCH_TEST_ADAPTER names another. A missing adapter fails the test, with how
to get one, unless SCREWBATCH_TEST_SKIP_GPU=1 says to skip the GPU tests; with CI=true it fails
regardless (CI's machines have lavapipe)."""

import os
import warnings

import pytest

import screwbatch as sb

GET = "install mesa-vulkan-drivers for lavapipe"


def _skip_reason(what):
    """Fails the test over `what` (the adapter missing, and why), unless the variable allows
    skipping: then the reason to give."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true and {what}: the GPU tests must run here", pytrace=False)
    if os.environ.get("SCREWBATCH_TEST_SKIP_GPU") != "1":
        pytest.fail(f"{what}: {GET}, or set SCREWBATCH_TEST_SKIP_GPU=1 to skip the GPU tests",
                    pytrace=False)
    return f"SCREWBATCH_TEST_SKIP_GPU=1: {what}"


def open_gpu():
    """The test adapter, opened; RuntimeError where there is none."""
    adapter = os.environ.get("SCREWBATCH_TEST_ADAPTER") or None
    return sb.Gpu(fallback=adapter is None, adapter=adapter)


def gpu_or_skip():
    """The test adapter, or the rule above: a failure, or with the variable a skip."""
    try:
        return open_gpu()
    except RuntimeError as e:
        error = e  # failed or skipped outside the handler, so that pytest shows the one message
    pytest.skip(_skip_reason(f"no GPU adapter ({error})"))


def gpu_or_none():
    """The test adapter, for a test whose GPU part is one of several: None where the variable
    allows skipping it, with a warning that pytest's summary shows."""
    try:
        return open_gpu()
    except RuntimeError as e:
        error = e
    warnings.warn(_skip_reason(f"no GPU adapter, the GPU cases left out ({error})"))
    return None


def has_f64(gpu):
    """Whether `gpu` computes in f64, for a test that checks f64 where it can: without
    SHADER_F64 the test fails, as a missing adapter does, unless SCREWBATCH_TEST_F64_OPTIONAL=1
    says that this run's adapter is known to lack it; then the f64 part is left out, with a
    warning."""
    if gpu.supports_f64:
        return True
    what = f"the adapter '{gpu.name}' lacks SHADER_F64"
    if os.environ.get("SCREWBATCH_TEST_F64_OPTIONAL") != "1":
        pytest.fail(f"{what}, so the f64 checks cannot run: use lavapipe (mesa-vulkan-drivers), "
                    "or set SCREWBATCH_TEST_F64_OPTIONAL=1 to skip them", pytrace=False)
    warnings.warn(f"SCREWBATCH_TEST_F64_OPTIONAL=1: {what}, the f64 checks left out")
    return False
