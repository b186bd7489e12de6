#!/usr/bin/env python3
"""Writes the malformed BVH corpus next to this script.

Every file is a small hand-written BVH (a hip, a thigh and an End Site; no bytes from any real
file) with one defect. Each must make mograph::parse_bvh throw a ParseError naming the file and a
line > 0; tests/test_bvh.cpp reads every *.bvh here and checks a phrase for each.
Run: python3 tests/data/malformed/bvh/make_corpus.py
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))

H = """HIERARCHY
ROOT hip
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT thigh
  {
    OFFSET 0 -40 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -45 0
    }
  }
}
"""
M = "MOTION\nFrames: 2\nFrame Time: 0.0083333\n"
L1 = "0 90 0 0 0 0 10 20 30\n"
L2 = "1 90 0 5 0 0 10 20 30\n"
GOOD = H + M + L1 + L2
ROT3 = "CHANNELS 3 Zrotation Xrotation Yrotation"

FILES = {
    "empty.bvh": "",
    "whitespace_only.bvh": " \n\t\r\n\n",
    "no_hierarchy.bvh": GOOD.replace("HIERARCHY\n", ""),
    "missing_motion.bvh": H,
    "missing_motion_keyword.bvh": H + M.replace("MOTION\n", "") + L1 + L2,
    "missing_frames_line.bvh": H + "MOTION\nFrame Time: 0.0083333\n" + L1 + L2,
    "missing_frame_time.bvh": H + "MOTION\nFrames: 2\n" + L1 + L2,
    "frames_too_few_lines.bvh": H + M.replace("Frames: 2", "Frames: 3") + L1 + L2,
    "frames_too_many_lines.bvh": H + M.replace("Frames: 2", "Frames: 1") + L1 + L2,
    "frames_zero.bvh": H + M.replace("Frames: 2", "Frames: 0"),
    "frames_negative.bvh": H + M.replace("Frames: 2", "Frames: -2") + L1 + L2,
    "frames_not_a_number.bvh": H + M.replace("Frames: 2", "Frames: two") + L1 + L2,
    "frames_huge.bvh": H + M.replace("Frames: 2", "Frames: 99999999999") + L1 + L2,
    "frames_near_limit.bvh": H + M.replace("Frames: 2", "Frames: 9999999") + L1 + L2,
    "non_number_value.bvh": H + M + L1 + "1 90 0 abc 0 0 10 20 30\n",
    "nan_value.bvh": H + M + L1 + "1 90 0 nan 0 0 10 20 30\n",
    "inf_value.bvh": H + M + L1 + "1 90 0 0 0 -inf 10 20 30\n",
    "overflow_value.bvh": H + M + L1 + "1 90 0 0 0 1e999 10 20 30\n",
    "nan_offset.bvh": GOOD.replace("OFFSET 0 -40 0", "OFFSET 0 NaN 0"),
    "offset_two_numbers.bvh": GOOD.replace("OFFSET 0 -40 0", "OFFSET 0 -40"),
    "comma_decimal.bvh": H + M + L1 + "1 90,5 0 0 0 0 10 20 30\n",
    "missing_close_brace.bvh": GOOD.replace("    }\n  }\n}\n", "    }\n}\n"),
    "missing_open_brace.bvh": GOOD.replace("  JOINT thigh\n  {\n", "  JOINT thigh\n"),
    "unknown_channel.bvh": GOOD.replace(ROT3, "CHANNELS 3 Zrotation Wrotation Yrotation"),
    "duplicate_channel.bvh": GOOD.replace(ROT3, "CHANNELS 3 Zrotation Xrotation Zrotation"),
    "mixed_three_channels.bvh": GOOD.replace(ROT3, "CHANNELS 3 Zrotation Xposition Yrotation"),
    "channels_count_mismatch.bvh": GOOD.replace(ROT3, "CHANNELS 6 Zrotation Xrotation Yrotation"),
    "channels_count_four.bvh": GOOD.replace(ROT3, "CHANNELS 4 Zrotation Xrotation Yrotation Xposition"),
    "channels_count_text.bvh": GOOD.replace("CHANNELS 3 Zrotation", "CHANNELS three Zrotation"),
    "joint_without_channels.bvh": GOOD.replace("    " + ROT3 + "\n", ""),
    "end_site_with_channels.bvh": GOOD.replace("      OFFSET 0 -45 0\n", "      OFFSET 0 -45 0\n      " + ROT3 + "\n"),
    "joint_after_end_site.bvh": GOOD.replace(
        "      OFFSET 0 -45 0\n    }\n",
        "      OFFSET 0 -45 0\n    }\n    JOINT shin\n    {\n      OFFSET 0 -45 0\n      " + ROT3 + "\n    }\n"),
    "joint_inside_end_site.bvh": GOOD.replace(
        "      OFFSET 0 -45 0\n",
        "      OFFSET 0 -45 0\n      JOINT toe\n      {\n        OFFSET 0 0 5\n        " + ROT3 + "\n      }\n"),
    "second_root.bvh": H + H.replace("HIERARCHY\n", "").replace("hip", "hip2") + M + L1 + L2,
    "frame_time_zero.bvh": GOOD.replace("Frame Time: 0.0083333", "Frame Time: 0"),
    "frame_time_negative.bvh": GOOD.replace("Frame Time: 0.0083333", "Frame Time: -0.0083333"),
    "frame_time_text.bvh": GOOD.replace("Frame Time: 0.0083333", "Frame Time: fast"),
    "frame_time_inf.bvh": GOOD.replace("Frame Time: 0.0083333", "Frame Time: inf"),
    "too_few_values.bvh": H + M + L1 + "1 90 0 5 0 0 10 20\n",
    "too_many_values.bvh": H + M + L1 + "1 90 0 5 0 0 10 20 30 40\n",
    "huge_angle.bvh": H + M + L1 + "1 90 0 5 0 0 1e300 20 30\n",
    "garbage_in_hierarchy.bvh": GOOD.replace("  JOINT thigh\n", "  JIONT thigh\n"),
    "root_without_name.bvh": GOOD.replace("ROOT hip", "ROOT"),
    "end_without_site.bvh": GOOD.replace("End Site", "End Point"),
    # Issue 11: rates outside 1..10000 Hz and coordinates more than 1 km from the origin.
    "frame_time_huge.bvh": GOOD.replace("Frame Time: 0.0083333", "Frame Time: 1e20"),
    "frame_time_tiny.bvh": GOOD.replace("Frame Time: 0.0083333", "Frame Time: 0.00001"),
    "absurd_position.bvh": H + M + L1 + "500000000 90 0 5 0 0 10 20 30\n",
}

if __name__ == "__main__":
    for name, text in FILES.items():
        with open(os.path.join(HERE, name), "w", newline="") as f:
            f.write(text)
    with open(os.path.join(HERE, "binary_garbage.bvh"), "wb") as f:
        f.write(bytes((i * 37 + 11) % 256 for i in range(600)))
    with open(os.path.join(HERE, "nul_bytes.bvh"), "wb") as f:
        f.write(GOOD.replace("OFFSET 0 -40 0", "OFFSET 0 -4\0 0").encode())
    print(len(FILES) + 2, "files")
