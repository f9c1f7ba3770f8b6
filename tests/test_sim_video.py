"""H.264 videos: written by imageio-ffmpeg's encoder, read back by OpenCV's decoder."""

import cv2
import numpy as np

from tactile_lfd.sim.video import H264Writer


def test_an_h264_video_decodes_elsewhere_frame_for_frame(tmp_path):
    path = tmp_path / "videos" / "episode.mp4"
    levels = [0, 60, 120, 180, 240, 90, 30]
    with H264Writer(path, fps=30) as writer:
        for level in levels:
            writer.write(np.full((47, 65, 3), level, np.uint8))  # odd sides: padded
    assert writer.frames == len(levels)
    capture = cv2.VideoCapture(str(path))
    codec = int(capture.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little")
    decoded = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        decoded.append(frame)
    capture.release()
    assert codec in (b"h264", b"avc1")
    assert len(decoded) == len(levels)
    assert all(frame.shape == (48, 66, 3) for frame in decoded)
    # the picture itself, not only its size (lossy: within a few grey levels)
    np.testing.assert_allclose([f[:47, :65].mean() for f in decoded], levels, atol=3)
    data = path.read_bytes()
    assert data.index(b"moov") < data.index(b"mdat")  # faststart: the index comes first


def test_no_frame_no_file(tmp_path):
    writer = H264Writer(tmp_path / "empty.mp4", fps=30)
    writer.close()
    assert writer.frames == 0 and not (tmp_path / "empty.mp4").exists()
