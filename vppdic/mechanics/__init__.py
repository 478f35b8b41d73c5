"""Four-point-bending statics, EI fits, and synchronisation of frames to the load log."""
from vppdic.mechanics.fourpoint import (deflections_from_curvature, deflections_from_section_law,
                                        ei_from_load_point_slope, ei_from_midspan_slope,
                                        elastic_load_point_deflection, elastic_midspan_deflection,
                                        load_from_moment, moment_along_span, moment_constant_region,
                                        shear_span_mm)
from vppdic.mechanics.stiffness import (StiffnessResult, fit_flexural_stiffness,
                                        fit_moment_curvature)

__all__ = ["deflections_from_curvature", "deflections_from_section_law", "ei_from_load_point_slope",
           "ei_from_midspan_slope", "elastic_load_point_deflection", "elastic_midspan_deflection",
           "load_from_moment", "moment_along_span", "moment_constant_region", "shear_span_mm",
           "StiffnessResult", "fit_flexural_stiffness", "fit_moment_curvature"]
