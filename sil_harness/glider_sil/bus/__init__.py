"""Buses of the SIL: the python-can `lcm` interface plugin (raw CAN frames on an LCM channel).
The DBC codec and the safety layer live in glider_tools.can_codec (shared with the CAN log
decoder)."""
