scanners:
  - name: rear
    host: 192.168.0.1
    side: positive
    frequency_hz: 50
    resolution_deg: 0.25
sphere:
  radius_m: 0.075
