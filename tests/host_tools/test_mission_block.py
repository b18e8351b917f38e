"""A mission as its upload frames (glider_tools.mission_block): any mission the spec allows fits
the DBC's frames and comes back from them (to the signals' resolution); the block CRC is the DBC's
CRC-16/CCITT-FALSE; what does not fit is refused with the signal named. The firmware's side of the
same frames: firmware/tests/test_mission_upload.cpp (it decodes a block this module wrote)."""
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glider_tools.can_codec import Checker, Encoder, load_db
from glider_tools.mission_block import (ACK, POLAR_SIGNALS, PRIOR_SIGNALS, MissionBlock, accepted_mission,
                                        block_crc, crc16_ccitt, encode_block)
from glider_tools.mission_spec import spec

S = spec()


def _range(key):
    p = S.mission[key]
    return p.min, p.max


def test_crc16_is_ccitt_false():
    assert crc16_ccitt(b"123456789") == 0x29B1  # the catalogue's check value


def test_the_frames_carry_every_mission_the_spec_allows():
    db = load_db()
    sig = lambda m, n: db.get_message_by_name(m).get_signal_by_name(n)  # noqa: E731
    for (msg, name), key in {("MISSION_BAND", "depth_max"): "target_depth", ("MISSION_BAND", "depth_min"): "depth_min",
                             ("MISSION_BAND", "capture_radius"): "capture_radius", ("MISSION_HEADER", "dives"): "dives",
                             ("MISSION_HEADER", "yos"): "yos_per_surfacing",
                             **{("MISSION_PRIORS", sig): key for key, sig in PRIOR_SIGNALS.items()},
                             **{("MISSION_POLAR", sig): key for key, sig in POLAR_SIGNALS.items()}}.items():
        lo, hi = _range(key)
        assert sig(msg, name).minimum <= lo and hi <= sig(msg, name).maximum, (msg, name)
    n = S.params["max_waypoints"].value
    assert 2 ** sig("MISSION_WAYPOINT", "index").length >= n
    assert sig("MISSION_HEADER", "waypoints").maximum >= n and sig("MISSION_ACK", "waypoints").maximum >= n
    assert sig("GUIDANCE_NAV", "reached").maximum >= n  # all reached is n, not 0
    assert 2 ** sig("MISSION_HEADER", "version").length > S.params["mission_format_version"].max
    for key in ("guidance", "steering"):
        assert len(S.mission[key].choices) <= 2 ** sig("MISSION_HEADER", key).length
    assert sig("MISSION_HEADER", "identify_polar").length >= 1


def _decoded(frames):
    checker = Checker()
    out = []
    for fid, data in frames:
        d = checker.check(fid, data)
        assert d.status == "ok"
        out.append((d.name, d.values))
    return out


missions = st.builds(
    MissionBlock,
    target_depth=st.floats(*_range("target_depth")), dives=st.integers(*_range("dives")),
    guidance=st.sampled_from(S.mission["guidance"].choices),
    waypoints=st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), max_size=S.params["max_waypoints"].value),
    depth_min=st.floats(*_range("depth_min")), yos_per_surfacing=st.integers(*_range("yos_per_surfacing")),
    capture_radius=st.floats(*_range("capture_radius")), steering=st.sampled_from(S.mission["steering"].choices),
    identify_polar=st.booleans(), **{key: st.floats(*_range(key)) for key in PRIOR_SIGNALS | POLAR_SIGNALS})


@settings(max_examples=60, deadline=None)
@given(missions)
def test_a_mission_comes_back_from_its_frames(m):
    frames = encode_block(m, Encoder())
    dec = _decoded(frames)
    assert [n for n, _ in dec] == (["MISSION_HEADER", "MISSION_BAND", "MISSION_PRIORS", "MISSION_POLAR"]
                                   + ["MISSION_WAYPOINT"] * len(m.waypoints))
    header_bytes = frames[0][1]
    assert dec[0][1]["block_crc"] == block_crc(header_bytes, [d for _, d in frames[1:]])
    ack = (ACK, {"reason": 0, "block_crc": dec[0][1]["block_crc"]})
    back = accepted_mission(dec + [ack])
    assert (back.dives, back.yos_per_surfacing, back.guidance, back.steering, back.identify_polar) == \
        (m.dives, m.yos_per_surfacing, m.guidance, m.steering, m.identify_polar)
    assert back.target_depth == pytest.approx(m.target_depth, abs=0.005)   # 0.01 m LSB, rounded
    assert back.depth_min == pytest.approx(m.depth_min, abs=0.005)
    assert back.capture_radius == pytest.approx(m.capture_radius, abs=0.05)
    assert len(back.waypoints) == len(m.waypoints)
    for (e, n), (e2, n2) in zip(m.waypoints, back.waypoints):
        assert abs(e - e2) <= 0.25 and abs(n - n2) <= 0.25                  # 0.5 m LSB, rounded
    for key in ("prior_drag", "prior_drag_sigma", *POLAR_SIGNALS):          # 0.001 LSB, rounded
        assert getattr(back, key) == pytest.approx(getattr(m, key), abs=0.0005 + 1e-12)
    for key in ("prior_ballast", "prior_ballast_sigma"):                    # 0.1 cc LSB, rounded
        assert getattr(back, key) == pytest.approx(getattr(m, key), abs=0.5e-7 + 1e-15)


def test_only_an_accepted_block_is_the_flown_mission():
    good = MissionBlock(waypoints=[(100.0, 0.0)])
    other = MissionBlock(waypoints=[(0.0, 900.0)])
    enc = Encoder()
    a, b = _decoded(encode_block(good, enc)), _decoded(encode_block(other, enc))
    crc = lambda blk: blk[0][1]["block_crc"]  # noqa: E731
    assert accepted_mission(a + b) is None                                  # nothing acknowledged
    refused = (ACK, {"reason": S.refusals.index("DEPTH_BAND"), "block_crc": crc(b)})
    assert accepted_mission(a + b + [refused]) is None
    assert accepted_mission(a + [(ACK, {"reason": 0, "block_crc": crc(a)})] + b + [refused]).waypoints == [(100.0, 0.0)]


def test_what_the_frames_cannot_carry_is_refused_with_its_signal():
    with pytest.raises(ValueError, match="MISSION_WAYPOINT.east"):
        encode_block(MissionBlock(waypoints=[(3e6, 0.0)]))
    with pytest.raises(ValueError, match="MISSION_HEADER.waypoints"):
        encode_block(MissionBlock(waypoints=[(1.0, 1.0)] * 40))
    with pytest.raises(ValueError, match="steering"):
        encode_block(MissionBlock(steering="zigzag"))
    with pytest.raises(ValueError, match="MISSION_PRIORS.drag_sigma"):
        encode_block(MissionBlock(prior_drag_sigma=2.0))
    with pytest.raises(ValueError, match="MISSION_POLAR.K"):
        encode_block(MissionBlock(prior_K=0.6))
