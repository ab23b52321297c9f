scanners:
  - name: rear
    host: 192.168.0.1
    side: positive
  - name: rear
    host: 192.168.0.2
    side: negative
