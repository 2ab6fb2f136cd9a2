"""A run that does not fit in memory is refused with a ScenarioError naming `robots`, before
anything is allocated — under an address-space limit it used to abort the interpreter."""

import subprocess
import sys
import textwrap

import pytest

import coop

CHILD = textwrap.dedent("""
    import resource, sys
    import numpy as np
    import coop
    limit = int(sys.argv[1])
    algorithm = sys.argv[2] if len(sys.argv) > 2 else "franchi"
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    n = 2_000_000
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    robots = coop.robots.arrays(np.c_[np.cos(a), np.sin(a)], 0.0)
    algo = {"franchi": coop.algorithms.Franchi(), "consensus": coop.algorithms.Consensus(),
            "transport_pi": coop.algorithms.TransportPI(k=1.0)}[algorithm]
    sc = coop.Scenario(payload=coop.Payload.disc(1.0, mass_kg=1e6), robots=robots,
                       graph={"kind": "circulant", "offsets": [666_667]},
                       algorithm=algo, duration_s=0.1, dt_s=0.01,
                       record=coop.Record(every=10**6, channels=[]))
    try:
        coop.run(sc)
    except coop.ScenarioError as e:
        print("REFUSED", e.field, "|", e)
        sys.exit(0)
    except MemoryError as e:
        print("MEMORYERROR", e)
        sys.exit(0)
    print("RAN")
""")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc are Linux's")
def test_two_million_robots_under_a_3_gb_limit_are_refused_not_aborted():
    r = subprocess.run([sys.executable, "-c", CHILD, str(3 << 30)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    assert r.stdout.startswith("REFUSED robots"), r.stdout
    assert "GiB" in r.stdout


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc are Linux's")
@pytest.mark.parametrize("algorithm", ["consensus", "transport_pi", "franchi"])
@pytest.mark.parametrize("limit", [int(2.5e9), int(1.9e9)])
def test_two_million_robots_under_a_tight_limit_are_refused_or_run_never_aborted(algorithm, limit):
    """Under 2.5 GB consensus and transport_pi fit (≈ 1.3 GiB) and run; franchi (≈ 7 GiB) is
    refused. Near the edge a run must be refused or run — or, if an allocation the estimate
    missed still fails, raise MemoryError — but never abort the interpreter."""
    r = subprocess.run([sys.executable, "-c", CHILD, str(limit), algorithm], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    out = r.stdout.strip().splitlines()[-1]
    assert out.startswith(("REFUSED robots", "RAN", "MEMORYERROR")), r.stdout
    if algorithm == "franchi":
        assert out.startswith("REFUSED robots") and "GiB" in out, out


def test_max_memory_bytes_names_robots():
    sc = coop.Scenario(payload=coop.Payload.disc(1.0, mass_kg=10.0),
                       robots=coop.robots.on_circle(20_000, radius_m=1.0, as_arrays=True),
                       algorithm=coop.algorithms.Consensus(), duration_s=0.1, dt_s=0.01,
                       record=coop.Record(channels=[]), execution={"max_memory_bytes": 10 << 20})
    with pytest.raises(coop.ScenarioError) as e:
        sc.validate()
    assert e.value.field == "robots" and "max_memory_bytes" in str(e.value)


def test_a_recording_that_does_not_fit_names_record():
    sc = coop.Scenario(payload=coop.Payload.disc(1.0, mass_kg=10.0),
                       robots=coop.robots.on_circle(20_000, radius_m=1.0, as_arrays=True),
                       algorithm=coop.algorithms.Consensus(), duration_s=0.1, dt_s=0.01,
                       execution={"max_memory_bytes": 10 << 20})
    with pytest.raises(coop.ScenarioError) as e:
        sc.validate()
    assert e.value.field == "record"
