# The paper's van: three scanners, one of them on the negative side.
scanners:
  - name: left
    host: 192.168.0.11
    port: 2112
    side: positive
    frequency_hz: 25
    resolution_deg: 0.1667
  - name: rear
    host: 192.168.0.12
    port: 2112
    side: positive
    scan_config: keep
  - name: right
    host: 192.168.0.13
    port: 2112
    side: negative
    echo: 1
sphere:
  radius_m: 0.075
tracking:
  absent_s: 1.5
results:
  dir: /var/lib/lmscald
beep:
  device: stderr
