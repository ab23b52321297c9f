scanners:
  - name: rear
    host: 192.168.0.1
    port: 99999
    side: positive
sphere:
  radius_m: -1
