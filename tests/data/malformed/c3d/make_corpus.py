#!/usr/bin/env python3
"""Writes the malformed C3D corpus next to this script.

Every file is derived from a tiny C3D synthesized here (Intel, float storage, 2 markers,
3 frames; no bytes from any real file). Each defect must make mograph::parse_c3d throw a
ParseError naming the file and a byte offset (tests/test_c3d.cpp reads every *.c3d here).
Run: python3 tests/data/malformed/c3d/make_corpus.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def group(gid, name):
    n = name.encode()
    return struct.pack('<bb', len(n), -gid) + n + struct.pack('<hB', 3, 0)


def param(gid, name, ptype, dims, data):
    n = name.encode()
    body = struct.pack('<bB', ptype, len(dims)) + bytes(dims) + data + b'\0'
    return struct.pack('<bb', len(n), gid) + n + struct.pack('<h', 2 + len(body)) + body


def build(used=2, labels=('LFHD', 'LANK'), rate=120.0, scale=-1.0, units='mm', proc=84,
          key=0x50, pointer=2, data_start=None, last=3, frames=3, analog_used=0,
          analog_rate=120.0, extra=b'', cut=None, loop=False, label_dims=None, floats={}, far=None):
    """floats: {(group id, name): value} writes that parameter as a float instead."""
    lab = b''.join(s.encode().ljust(8) for s in labels)
    recs = [group(1, 'POINT'),
            param(1, 'USED', 2, [], struct.pack('<H', used)),
            param(1, 'DATA_START', 2, [], struct.pack('<H', data_start or 3)),
            param(1, 'SCALE', 4, [], struct.pack('<f', scale)),
            param(1, 'RATE', 4, [], struct.pack('<f', rate)),
            param(1, 'FRAMES', 2, [], struct.pack('<H', frames)),
            param(1, 'UNITS', -1, [len(units)], units.encode()),
            param(1, 'LABELS', -1, label_dims or [8, len(labels)], lab),
            group(2, 'ANALOG'),
            param(2, 'USED', 2, [], struct.pack('<H', analog_used)),
            param(2, 'RATE', 4, [], struct.pack('<f', analog_rate))]
    for i, r in enumerate(recs):
        for (gid, name), v in floats.items():
            if r[1] == gid and r[2:2 + r[0]] == name.encode():
                recs[i] = param(gid, name, 4, [], struct.pack('<f', v))
    if loop:  # the RATE record links back to the start of the USED record
        start = sum(len(r) for r in recs[:4])
        here = start + 2 + len('RATE')
        target = len(recs[0])
        recs[4] = recs[4][:2 + 4] + struct.pack('<h', target - here) + recs[4][2 + 4 + 2:]
    params = b''.join(recs) + extra
    # The last record ends the chain (next = 0 is also accepted; a zero name length ends it here).
    params += b'\0\0'
    assert 4 + len(params) <= 512
    header = struct.pack('<BBHHHHHfHHf', pointer, key, used, 0, 1, last, 0, scale, data_start or 3, 0, rate)
    out = header.ljust(512, b'\0')
    out += (struct.pack('<BBBB', 1, 0x50, 1, proc) + params).ljust(512, b'\0')
    for f in range(3):
        for m in range(min(used, 2)):
            x = far if (far is not None and f == 1 and m == 1) else 10.0 * m + f
            out += struct.pack('<4f', x, 20.0, 1000.0 + f, 0.0)
    return out if cut is None else out[:cut]


CORPUS = {
    'empty.c3d': b'',
    'truncated_header.c3d': build(cut=100),
    'not_c3d_key.c3d': build(key=0x41),
    'param_pointer_zero.c3d': build(pointer=0),
    'param_pointer_past_file.c3d': build(pointer=250),
    'bad_processor_type.c3d': build(proc=99),
    'param_block_loops.c3d': build(loop=True),
    'param_runs_past_file.c3d': build(cut=512 + 60),
    'param_data_past_file.c3d': build(extra=param(1, 'BIG', -1, [255, 255], b'x' * 10)),
    'param_bad_type.c3d': build(extra=param(1, 'ODD', 3, [], b'abc')),
    'point_count_past_file.c3d': build(used=9000),
    'too_many_markers.c3d': build(used=20000),
    'frames_past_file.c3d': build(last=60000),
    'data_start_past_file.c3d': build(data_start=200),
    'truncated_data.c3d': build(cut=1024 + 2 * 3 * 16 - 5),
    'zero_rate.c3d': build(rate=0.0),
    'nan_rate.c3d': build(rate=math.nan),
    'nan_scale.c3d': build(scale=math.nan),
    'label_count_mismatch.c3d': build(labels=('LFHD',)),
    'bad_units.c3d': build(units='ft'),
    'no_points.c3d': build(used=0),
    'analog_rate_not_whole.c3d': build(analog_used=1, analog_rate=100.0),
    'analog_past_file.c3d': build(analog_used=8, analog_rate=1200.0),
    # Counts written as floats out of any integer range: must be rejected, not converted.
    'used_float_nan.c3d': build(floats={(1, 'USED'): math.nan}),
    'used_float_huge.c3d': build(floats={(1, 'USED'): 1e30}),
    'data_start_float_huge.c3d': build(floats={(1, 'DATA_START'): 1e30}),
    'frames_float_huge.c3d': build(floats={(1, 'FRAMES'): 1e30}),
    'analog_used_float_huge.c3d': build(floats={(2, 'USED'): 1e30}),
    'analog_rate_huge.c3d': build(analog_used=1, analog_rate=1e30),
    # Issue 11: rates outside 1..10000 Hz, a marker 1e30 mm from the origin.
    'rate_tiny.c3d': build(rate=2.6e-17),
    'rate_huge.c3d': build(rate=1e6),
    'absurd_coordinates.c3d': build(far=1e30),
}

if __name__ == '__main__':
    for name, data in CORPUS.items():
        with open(os.path.join(HERE, name), 'wb') as f:
            f.write(data)
    print('wrote %d files' % len(CORPUS))
