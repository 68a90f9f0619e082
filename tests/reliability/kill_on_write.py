#!/usr/bin/env python3
"""Usage: kill_on_write.py DIR MAX_DELAY_US SEED -- COMMAND...

Runs COMMAND in its own session, watches DIR, and SIGKILLs the whole session a random 0..MAX_DELAY_US
microseconds after the first change in DIR (a new entry, or an entry whose size, mtime or inode
changed): a kill aimed into the moment the command writes its outputs, which blind random kills
hit only rarely (writing a map takes milliseconds of a run of hundreds). Exit status: the
command's (137 when killed); prints "killed" or "finished" on stdout.
"""
import os
import random
import signal
import subprocess
import sys
import time


def snapshot(d):
    out = {}
    with os.scandir(d) as it:
        for e in it:
            try:
                st = e.stat(follow_symlinks=False)
            except FileNotFoundError:
                continue
            out[e.name] = (st.st_size, st.st_mtime_ns, st.st_ino)
    return out


def main():
    d, max_delay_us, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    cmd = sys.argv[sys.argv.index("--") + 1:]
    rng = random.Random(seed)
    before = snapshot(d)
    with open(os.devnull, "wb") as null:
        p = subprocess.Popen(cmd, stdout=null, stderr=null, start_new_session=True)
        while p.poll() is None:
            if snapshot(d) != before:
                delay = rng.uniform(0, max_delay_us) / 1e6
                end = time.perf_counter() + delay
                while time.perf_counter() < end:  # busy wait: sleep() is too coarse
                    pass
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                p.wait()
                print("killed" if p.returncode < 0 else "finished")
                return 137 if p.returncode < 0 else p.returncode
            time.sleep(0.0001)
    print("finished")
    return p.returncode


if __name__ == "__main__":
    sys.exit(main())
