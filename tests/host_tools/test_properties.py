"""Property tests (hypothesis, issue 11): the Python CAN codec against cantools and under any
input, and the scenario, vehicle and campaign loaders under any document. A loader either gives
a valid object or raises its own error with a message; it never raises anything else."""
import math
import os
import tomllib
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glider_sil.campaign.spec import CampaignError, load_campaign
from glider_sil.plant.currents import ScenarioError
from glider_sil.scenario import load_scenario
from glider_tools.can_codec import Checker, Encoder, codec_by_name, load_db
from glider_tools.vehicle import DEFAULT_VEHICLE, VehicleError, load_vehicle

DB = load_db()
MESSAGES = [m for m in DB.messages if not m.is_multiplexed()]
# GG_HYPOTHESIS_EXAMPLES=3000 for a deeper search (3000 each: clean, 2026-12-16)
FAST = settings(max_examples=int(os.environ.get("GG_HYPOTHESIS_EXAMPLES", "200")), deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])

# any TOML value: what a user may type where a number, a name or a table belongs
scalars = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**40, 2**40), st.booleans(),
                    st.text(max_size=12))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                      max_leaves=8)


def _physical(sg, draw):
    lo = sg.minimum if sg.minimum is not None else -(2 ** (sg.length - 1)) * sg.conversion.scale
    hi = sg.maximum if sg.maximum is not None else lo + ((1 << sg.length) - 1) * sg.conversion.scale
    return draw(st.floats(min_value=lo, max_value=hi, allow_nan=False))


@st.composite
def message_and_values(draw):
    m = draw(st.sampled_from(MESSAGES))
    vals = {sg.name: _physical(sg, draw) for sg in m.signals if sg.name not in ("counter", "crc")}
    return m, vals


@FAST
@given(message_and_values())
def test_any_in_range_frame_round_trips_within_half_an_lsb_and_passes_the_checker(mv):
    m, vals = mv
    fid, data = Encoder(DB).encode(m.name, vals)
    d = Checker(DB).check(fid, data)
    assert d.status == "ok" and d.name == m.name
    for sg in m.signals:
        if sg.name in vals:
            assert abs(d.values[sg.name] - vals[sg.name]) <= abs(sg.conversion.scale) / 2 + 1e-9, sg.name


@FAST
@given(st.sampled_from(MESSAGES), st.binary(min_size=8, max_size=8))
def test_the_fast_decoder_agrees_with_cantools_on_any_bytes(m, data):
    data = data[:m.length]
    ours = codec_by_name(DB, m.name).decode(data)
    theirs = m.decode(data, decode_choices=False, scaling=True)
    assert ours.keys() == theirs.keys()
    for k in ours:
        assert ours[k] == pytest.approx(theirs[k], abs=1e-12), k


@FAST
@given(st.lists(st.tuples(st.integers(0, 0x7FF), st.binary(max_size=16)), max_size=50))
def test_the_checker_takes_any_frames_and_counts_each_once(frames):
    c = Checker(DB)
    for fid, data in frames:
        d = c.check(fid, data)
        assert d.status in ("ok", "bad_crc", "repeat", "out_of_sequence", "unknown_id", "bad_length")
    s = c.stats.as_dict()
    assert sum(v for k, v in s.items() if k != "gap") == len(frames)


@FAST
@given(st.lists(st.integers(0, 15), min_size=1, max_size=60))
def test_a_counter_sequence_is_accepted_or_rejected_by_its_jump_alone(counters):
    """Good CRCs, any counter sequence: a repeat is rejected, a jump beyond the DBC's maximum is
    rejected (and resynchronised), everything else is accepted."""
    msg = codec_by_name(DB, "NAV_DEPTH")
    enc, c = Encoder(DB), Checker(DB)
    prev = None
    for k in counters:
        fid, data = enc.encode("NAV_DEPTH", {"depth": 10.0, "valid": 1}, counter=k)
        d = c.check(fid, data)
        jump = None if prev is None else (k - prev) & 0xF
        want = "ok" if jump is None or 1 <= jump <= c.max_jump else ("repeat" if jump == 0 else "out_of_sequence")
        assert d.status == want, (prev, k)
        prev = k
    assert msg.frame_id == fid


def _write(tmp_path: Path, doc: dict, name: str) -> Path:
    p = tmp_path / name
    p.write_text(tomli_w.dumps(doc))
    return p


SCENARIO_KEYS = ["name", "target_depth", "dives", "guidance", "initial", "V0", "gamma0", "seed", "hint_sigma",
                 "max_sim_time", "current_hint", "vehicle_scale", "current", "sensors", "faults", "unknown"]


@FAST
@given(st.dictionaries(st.sampled_from(SCENARIO_KEYS), values, min_size=1, max_size=5),
       st.dictionaries(st.sampled_from(["u_c", "w_c", "u_surface", "u_bottom", "z_bottom"]), values, max_size=3),
       st.lists(st.dictionaries(st.sampled_from(["kind", "frame", "sensor", "actuator", "at_step", "from_step",
                                                 "to_step", "probability", "value"]), values, max_size=4), max_size=2))
def test_any_scenario_document_loads_or_names_its_problem(tmp_path, doc, current, faults):
    doc = dict(doc)
    if current:
        doc["current"] = current
    if faults:
        doc["faults"] = faults
    try:
        sc = load_scenario(_write(tmp_path, doc, "s.toml"))
    except ScenarioError as e:
        assert str(e).startswith(str(tmp_path)) and "\n" not in str(e)
        return
    assert math.isfinite(sc.target_depth) and sc.target_depth > 0 and sc.dives >= 1
    assert all(math.isfinite(x) for x in (sc.current.u_surface, sc.current.u_bottom, sc.current.w_c))


def _leaves(doc: dict, prefix=()):
    for k, v in doc.items():
        if isinstance(v, dict):
            yield from _leaves(v, (*prefix, k))
        else:
            yield (*prefix, k)


VEHICLE = tomllib.loads(DEFAULT_VEHICLE.read_text())
VEHICLE_LEAVES = sorted(_leaves(VEHICLE))


@FAST
@given(st.sampled_from(VEHICLE_LEAVES), values)
def test_a_vehicle_file_with_any_one_value_changed_loads_or_names_its_problem(tmp_path, leaf, value):
    import copy
    doc = copy.deepcopy(VEHICLE)
    d = doc
    for k in leaf[:-1]:
        d = d[k]
    d[leaf[-1]] = value
    try:
        v = load_vehicle(_write(tmp_path, doc, "v.toml"))
    except VehicleError as e:
        assert "\n" not in str(e)
        return
    assert all(math.isfinite(x) for x in (v.C_D0, v.K, v.C_L_alpha, v.m_net, v.rho) if isinstance(x, float))


@FAST
@given(st.dictionaries(st.sampled_from(["name", "base", "seed", "compare", "member_timeout_s", "grid", "random", "x"]),
                       values, max_size=5))
def test_any_campaign_document_loads_or_names_its_problem(tmp_path, doc):
    doc = {"base": "default.toml"} | doc
    try:
        c = load_campaign(_write(tmp_path, doc, "c.toml"), members_dir=tmp_path / "m")
    except (CampaignError, ScenarioError) as e:
        assert "\n" not in str(e)
        return
    assert c.members and all((tmp_path / "m" / f"{m.name}.toml").exists() for m in c.members)


# The lockstep's fast can_batch_t coding (glider_sil/bus/lcm_can.py) against the generated one, the
# definition: the same bytes out for any frames, and the same frames (or the same failure) back for
# any datagram, well-formed or not.
_frames = st.lists(st.tuples(st.floats(0, 1e6, allow_nan=False), st.integers(0, 0x7FF), st.binary(max_size=8),
                             st.booleans()), max_size=64)


@given(_frames, st.integers(-2**63, 2**63 - 1))
def test_the_fast_batch_encoder_writes_what_lcm_gen_writes(frames, sender):
    import can
    from glider_sil.bus.lcm_can import encode_batch, encode_batch_lcm_gen
    msgs = [can.Message(timestamp=t, arbitration_id=i, data=d, is_extended_id=False, is_error_frame=e)
            for t, i, d, e in frames]
    assert encode_batch(msgs, sender) == encode_batch_lcm_gen(msgs, sender)


def _batch_datagrams():
    """can_batch_t's fingerprint and header with n_frames from -5 to 64 and a body of about n frames
    of 30 bytes (a few short or long), or any bytes at all."""
    from gg_lcm import can_batch_t
    head = can_batch_t._get_packed_fingerprint() + bytes(16)
    shaped = st.integers(-5, 64).flatmap(lambda n: st.binary(min_size=max(0, 30 * n - 3), max_size=max(0, 30 * n) + 5).map(
        lambda body: head + n.to_bytes(2, "big", signed=True) + body))
    return st.one_of(st.binary(max_size=200), shaped)


@given(_batch_datagrams())
def test_the_fast_batch_decoder_reads_what_lcm_gen_reads_or_fails_as_it_does(data):
    import struct
    from gg_lcm import can_batch_t
    from glider_sil.bus.lcm_can import decode_batch
    try:
        ref = can_batch_t.decode(data)
    except (ValueError, struct.error) as e:
        with pytest.raises(type(e)):
            decode_batch(data)
        return
    sender, frames = decode_batch(data)
    assert sender == ref.sender
    assert frames == [(f.utime, f.sender, f.id, f.dlc, bytes(f.data), f.is_error) for f in ref.frames]
