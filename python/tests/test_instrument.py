"""The instrument from Python against the virtual device (the unchanged
firmware on simulated sensors) over a pseudo-terminal, started as a user
starts it: ``elastica sim-device``."""

import subprocess
import warnings

import pytest

import elastica_scale as es


@pytest.fixture()
def device(cli):
    p = subprocess.Popen([cli, "sim-device", "--scenario", "weight-sequence", "--seed", "2"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = p.stdout.readline().strip()
    assert line.startswith("port: "), (line, p.stderr.read() if p.poll() is not None else "")
    yield line[len("port: "):]
    p.terminate()
    p.wait(timeout=10)


def test_readings_stream_zero_and_configuration(device):
    with es.Instrument(device, unit="g") as scale:
        st = scale.status()
        assert st["board"] == "virtual" and st["firmware"].count(".") == 2
        r = scale.reading()
        assert {"t_s", "p2_g", "sigma_g", "stable", "status", "flags"} <= r.keys()
        rows = list(scale.stream(rate_hz=50, count=20))
        assert len(rows) == 20
        t = [row["t_s"] for row in rows]
        assert all(b > a for a, b in zip(t, t[1:])), t
        z = scale.zero()
        assert z["result"] == "ok" and "zero_g" in z
        t = scale.tare()
        assert t["result"] == "ok" and "tare_g" in t
        # This virtual scale counts its length absolutely: nothing to home.
        with pytest.raises(es.ElasticaError, match="home refused"):
            scale.home()
        after = scale.reading()
        if after["stable"] and after["p2_g"] is not None:
            assert abs(after["p2_g"]) <= 3 * after["sigma_g"] + after["d_g"]
        d0 = scale.get("scale_interval_n")
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            # A display setting: keeps the zero, so no note.
            assert scale.set("scale_interval_n", 0.02) == pytest.approx(0.02)
        assert scale.get("scale_interval_n") == pytest.approx(0.02)
        cfg = scale.config()
        assert cfg["scale_interval_n"] == pytest.approx(0.02) and len(cfg) > 20
        scale.set("scale_interval_n", d0)
        # A key that changes the weighing clears the zero, and says so.
        with pytest.warns(UserWarning, match="cleared"):
            scale.set("p1_n", cfg["p1_n"] * 1.0000001)
        with pytest.raises(es.InvalidInput, match="scale_intervall_n|nearest|did you mean"):
            scale.get("scale_intervall_n")
        with pytest.raises(es.InvalidInput):
            scale.set("scale_interval_n", -1)
    assert scale.closed
    with pytest.raises(es.DeviceError, match="closed"):
        scale.reading()


def test_a_stream_left_early_is_stopped(device):
    with es.Instrument(device) as scale:
        for i, _ in enumerate(scale.stream(rate_hz=100)):
            if i == 5:
                break
        # The stream stopped: the next request is answered at once.
        assert scale.status()["uptime_s"] > 0


def test_through_a_gateway_by_url_and_by_port(cli, device):
    g = subprocess.Popen([cli, "serve", "--port", device, "--http", "127.0.0.1:0",
                          "--sics", "127.0.0.1:0"],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        http = g.stdout.readline().strip()
        assert http.startswith("http: "), http
        url = http[len("http: "):]
        with es.Instrument(via=url) as scale:
            assert scale.status()["board"] == "virtual"
            assert "stable" in scale.reading()
        # The port a gateway holds is reached through it, as by elastica.
        with es.Instrument(device) as scale:
            assert scale.get("scale_interval_n") > 0
            assert len(list(scale.stream(rate_hz=20, count=3))) == 3
    finally:
        g.terminate()
        g.wait(timeout=10)


def test_no_port_and_no_device():
    with pytest.raises(es.DeviceError, match="cannot open /dev/nonexistent"):
        es.Instrument("/dev/nonexistent")
    with pytest.raises(es.InvalidInput, match="port"):
        es.Instrument()
    with pytest.raises(es.InvalidInput, match="unknown unit"):
        es.Instrument("/dev/null", unit="stone")
