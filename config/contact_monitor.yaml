# Parameters of the contact_monitor node (thresholds: railway practice, EN 50317/50367 as
# quoted in DESIGN.md section 4; defaults to adapt, not gospel).
contact_monitor:
  ros__parameters:
    window_s: 1.0
    stats_rate_hz: 10.0
    min_loss_duration_s: 0.0
    arc_min_duration_s: 0.005
    filter_cutoff_hz: 20.0
    min_statistical_force_n: 0.0
    max_std_ratio: 0.3
    max_arcing_percent: 0.2
    max_missing_samples: 0
