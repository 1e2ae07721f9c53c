"""EventLog: lines, the ring, and a stream that fails."""

from astro.vehicle.eventlog import EventLog


class FullDisk:
    def __init__(self):
        self.calls = 0

    def write(self, text):
        self.calls += 1
        raise OSError(28, "No space left on device")

    def flush(self):
        pass


def test_a_stream_that_fails_is_reported_once_and_the_lines_are_still_kept():
    # GIVEN a log on a full disk with an error callback
    errors = []
    stream = FullDisk()
    log = EventLog(stream, on_error=errors.append)
    # WHEN three lines are logged
    for i in range(3):
        log("DATA", f"line {i}")
    # THEN the failure is reported once, remembered, the stream dropped, the ring complete
    assert len(errors) == 1 and errors[0].errno == 28
    assert log.write_error is errors[0] and log.stream is None and stream.calls == 1
    assert len(log.lines("DATA")) == 3


def test_a_failing_error_callback_does_not_stop_the_logging():
    def boom(e):
        raise RuntimeError("no stderr either")

    log = EventLog(FullDisk(), on_error=boom)
    log("DATA", "x")
    assert log.write_error is not None and log.lines() == ["0.000 0.000 DATA x"]
