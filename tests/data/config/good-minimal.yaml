# Only the keys the contract fixes.
scanners:
  - name: rear
    host: 192.168.0.1
    port: 2112
    side: positive
sphere:
  radius_m: 0.075
results:
  dir: /var/lib/lmscald
beep:
  device: none
