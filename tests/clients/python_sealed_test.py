"""Strangers to a sealed hapfemd (python_sealed.sh): a plain session and one sealed with another
key get no answer (the server says nothing to what does not open). Usage: PORT OTHER_KEY_FILE"""
import sys
import time

from hapfem_client import Session, SessionError, read_key_file

port, other_key = int(sys.argv[1]), read_key_file(sys.argv[2])
for label, key in (("plain", None), ("another key", other_key)):
    s = Session(port=port, name=f"stranger ({label})", key=key)
    start = time.monotonic()
    try:
        s.connect(timeout_s=1.0, attempts=4, interval_s=0.25)
    except SessionError as e:
        assert "no answer" in str(e), e
        print(f"python_sealed_test: {label}: no answer in {time.monotonic() - start:.2f} s: ok")
    else:
        raise AssertionError(f"{label}: a sealed server welcomed a stranger")
    finally:
        s.close()
