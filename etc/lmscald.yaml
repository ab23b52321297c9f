# lmscald.yaml — configuration of the scanner calibration daemon.
#
# Keys marked "contract" are fixed by docs/design.md; every other key has the
# default shown and may be left out.  Unknown or duplicate keys are errors;
# check a file with:  lmscald -n -c /etc/lmscald/lmscald.yaml

scanners:                       # contract: one entry per LMS511, 1..8
  - name: rear                  # contract: [a-z0-9_-]+, unique
    host: 192.168.0.1           # contract: address or name of the scanner
    port: 2112                  # contract: CoLa-B host port
    side: positive              # contract: sphere centres on +y (housing top) or negative
    # scan_config: keep         # keep what the device has, or "set" the two below
    # frequency_hz: 25          # naming frequency_hz/resolution_deg implies scan_config: set
    # resolution_deg: 0.1667    # a pair the LMS5xx accepts (lmscald.yaml(5)); lmscald -n lists them
    # echo: 1                   # DISTk channel used for detection, 1..5 (>1 turns on all echoes)
    # connect_timeout_s: 5
    # answer_timeout_s: 5       # per request
    # boot_timeout_s: 120       # failures within this are reported as "booting"
    # watchdog_scans: 25        # no scan for this many periods (1 s at 25 Hz): reconnect
    # login_level: 3            # 2 maintenance, 3 authorised client, 4 service
    # password_hash: F4724744   # default: the documented hash of the level
    # record: /var/lib/lmscald/rear.bin   # append the raw device->host stream (for --replay)
    # range_noise_m: 0.007      # statistical range noise σ_r

sphere:
  radius_m: 0.075               # contract: reference sphere radius R

# detection:                    # per-scan circle fits (daemon/detect.h)
#   min_range_m: 0.1
#   max_range_m: 80
#   min_points: 5               # points of an arc after trimming
#   trim_end_beams: 1           # mixed pixels dropped at each end of an arc
#   radius_tol_m: 0.005         # accept r' <= R + radius_tol_m
#   rms_factor: 2.5             # accept residual RMS <= rms_factor * σ_r

# tracking:                     # fusion into fixes (daemon/track.h)
#   lock_min_scans: 25
#   lock_sigma_m: 0.001
#   assoc_dist_m: 0.03
#   absent_s: 1.0               # a sphere unseen this long is final
#   update_interval_s: 1.0
#   s_min_good_m: 0.015         # good placements: s_min <= S <= s_max
#   s_max_good_m: 0.055
#   min_points_good: 8

results:
  dir: /var/lib/lmscald         # contract: one JSON Lines file per UTC day
  # file: /var/lib/lmscald/results.jsonl   # or one fixed file (-o overrides both)

beep:
  device: none                  # contract: none, stderr (tones as lines), or an evdev path
                                # such as /dev/input/pcspkr (etc/70-lmscald-beeper.rules)
  # patterns:                   # optional; each a list of 1..8 [hz, seconds] steps,
  #                             # hz 0 (silence) or 20..20000, seconds 0.01..5;
  #                             # patterns not named keep these built-in steps
  #   locked_good:  [[2000, 0.15]]
  #   locked_poor:  [[1000, 0.1], [0, 0.1], [1000, 0.1], [0, 0.1], [1000, 0.1]]
  #   lost:         [[400, 0.5]]
  #   disconnected: [[400, 0.4], [800, 0.4], [400, 0.4], [800, 0.4]]
