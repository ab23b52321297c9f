scanners:
  - name: rear
    host: 192.168.0.1
    side: positive
    baud: 115200
results:
  dir: /var/lib/lmscald
