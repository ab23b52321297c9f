# etc/demo/lmscald.yaml — the daemon of the demo, against lms511-sim on
# loopback.  tools/demo.sh replaces the port with the one the simulator
# bound and adds a raw recording of the stream (for the report's ground
# profile); tones are printed as lines because a demo machine has no speaker.
scanners:
  - name: rear
    host: 127.0.0.1
    port: 2112
    side: positive
sphere:
  radius_m: 0.075
results:
  dir: build/demo/results
beep:
  device: stderr
