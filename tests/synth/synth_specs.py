"""Shared small scenes for the synth tests (kept tiny: the suite must stay fast)."""
import copy


BASE = {"name": "t", "seed": 5,
        "camera": {"width_px": 96, "height_px": 80, "pixel_size_mm": 0.05, "bit_depth": 8,
                   "frame_rate_Hz": 1.0, "n_frames": 3},
        "speckle": {"mean_radius_px": 2.75, "area_fraction": 0.5, "supersampling": 4},
        "deformation": {"kind": "none"}}

BEAM = {"name": "beam", "seed": 9,
        "camera": {"width_px": 160, "height_px": 120, "pixel_size_mm": 0.5, "bit_depth": 8,
                   "frame_rate_Hz": 1 / 270, "n_frames": 3},
        "speckle": {"mean_radius_px": 2.5},
        "specimen": {"vacuum_kPa": 52.0},
        "placement": {"origin_x_px": 79.5, "origin_y_px": 55.0},
        "deformation": {"kind": "beam", "EI_i_Nmm2": 32e5, "EI_p_Nmm2": 7.3e5, "rigid_fraction": 0.05},
        "test": {"log_rate_Hz": 2.0},
        "effects": [{"kind": "noise", "percent_of_range": 0.7}]}


def make(base=BASE, **over):
    spec = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(spec.get(k), dict):
            spec[k].update(v)
        else:
            spec[k] = v
    return spec


