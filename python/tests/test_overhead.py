"""The binding's per-call overhead beside the Rust step time (printed; run pytest with -s,
or `python -m flowmppi.bench`)."""

from flowmppi.bench import describe, overhead


def test_binding_overhead_per_call_is_small():
    r = overhead("mppi", ["mppi.samples=10"], repeats=300)
    print("\n" + describe(r))
    assert r["rust_median_s"] > 0
    # Loose on purpose (shared CI machines): the conversion of a few small arrays and the
    # output arrays cost microseconds, not milliseconds.
    assert r["overhead_s"] < 1e-3, describe(r)


def test_overhead_is_negligible_beside_a_cfm_step():
    r = overhead("cfm-mppi-star", None, repeats=15)
    print("\n" + describe(r))
    assert r["overhead_s"] < 0.05 * r["rust_median_s"] + 1e-3, describe(r)
