"""Counts the messages of an MCAP file with the official reader and prints
`messages N last_log_time T`.

    mcap_count.py stream FILE    the non-seeking reader (reads what a crashed file holds)
    mcap_count.py indexed FILE   the default indexed reader (needs a summary)
"""
import sys

from mcap.reader import NonSeekingReader, SeekingReader

mode, path = sys.argv[1], sys.argv[2]
n, last = 0, 0
with open(path, "rb") as f:
    if mode == "stream":
        reader = NonSeekingReader(f, validate_crcs=True)
        # In file order: sorting by log time would read to the (broken) end first.
        it = reader.iter_messages(log_time_order=False)
    else:
        reader = SeekingReader(f, validate_crcs=True)
        if reader.get_summary() is None:
            raise SystemExit("no summary: the indexed reader cannot open this file")
        it = reader.iter_messages()
    try:
        for _, _, m in it:
            n += 1
            last = max(last, m.log_time)
    except Exception as e:  # the end of a crashed file
        if mode != "stream":
            raise
        print(f"stopped: {type(e).__name__}: {e}", file=sys.stderr)
print(f"messages {n} last_log_time {last}")
