$schema: https://json-schema.org/draft/2020-12/schema
title: vppdic workflow configuration
description: Overrides of the option defaults, one section per stage. Generated from the option declarations
  (vppdic config --schema); do not edit by hand.
type: object
additionalProperties: false
properties:
  campaign:
    type: object
    description: Which tests to process.
    additionalProperties: false
    properties:
      raw_dir:
        type: string
        default: raw
        description: Root folder of lab data, raw/<campaign>/<test_id>/ (no unit)
      campaigns:
        type: array
        items:
          type: string
        default: []
        description: Glob patterns of campaign folders under raw_dir to process; '*' = all (no unit)
      synthetic_scenes:
        type: array
        items:
          type: string
        default: []
        description: Scene names (files <scenes_dir>/<name>.yaml) rendered to results/synthetic/ and processed
          as tests (no unit)
      scenes_dir:
        type: string
        default: ''
        description: Folder of the scene files; empty = the scenes shipped with the package (vppdic/scenes)
          (no unit)
      cards_dir:
        type: string
        default: ''
        description: Folder of the model parameter cards vppb.yaml, jcp.yaml, beams.yaml; empty = the
          cards shipped with the package (vppdic/cards) (no unit)
  ingest:
    type: object
    description: "Ingestion of raw-layout test folders (docs/design.md \xA74.2)."
    additionalProperties: false
    properties:
      decode_frames:
        type: string
        enum:
        - none
        - first
        - all
        default: first
        description: Which frames are fully decoded as a check; headers and truncation are always checked
          (no unit)
      pressure_band_kPa:
        type: number
        exclusiveMinimum: 0.0
        default: 5.0
        description: 'Plausibility band: a warning when the median logged vacuum during loading is further
          than this from the nominal vacuum, or when it drifts by more [kPa]'
      stiffness_min_Nmm2:
        type: number
        exclusiveMinimum: 0.0
        default: 100000.0
        description: 'Lowest plausible initial flexural stiffness estimated from the load log (below:
          a warning naming a likely unit mix-up) [N mm^2]'
      stiffness_max_Nmm2:
        type: number
        exclusiveMinimum: 0.0
        default: 100000000.0
        description: 'Highest plausible initial flexural stiffness estimated from the load log (above:
          a warning naming a likely unit mix-up) [N mm^2]'
  dic:
    type: object
    description: Subset DIC settings (paper Table III).
    additionalProperties: false
    properties:
      subset_px:
        type: integer
        minimum: 5
        default: 25
        description: Square subset size, odd; Table III uses 25 [px]; odd
      step_px:
        type: integer
        minimum: 1
        default: 8
        description: Grid step between subset centres; Table III uses 8 [px]
      shape_function:
        type: string
        enum:
        - zero
        - affine
        - quadratic
        default: affine
        description: 'Subset shape function; Table III: affine; quadratic = second order (docs/dic.md)
          (no unit)'
      interpolation:
        type: string
        enum:
        - bilinear
        - bicubic
        - bspline3
        default: bspline3
        description: 'Sub-pixel interpolation of the current image; Table III: cubic spline = bspline3
          (no unit)'
      presmoothing:
        type: string
        enum:
        - none
        - gaussian3
        - gaussian5
        default: gaussian5
        description: 'Gaussian presmoothing kernel; Table III: Gaussian 5 (no unit)'
      criterion:
        type: string
        enum:
        - znssd
        default: znssd
        description: 'Correlation criterion; Table III: ZNSSD (no unit)'
      max_iterations:
        type: integer
        minimum: 1
        default: 50
        description: IC-GN iteration cap per subset [1]
      convergence_tol:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.0001
        description: Norm of the warp-parameter update that ends IC-GN [px]
      min_zncc:
        type: number
        minimum: -1
        maximum: 1
        default: 0.9
        description: Converged points with ZNCC below this are flagged LOW_ZNCC [1]
      min_contrast:
        type: number
        minimum: 0
        default: 0.0
        description: 'Optional fixed floor: subset grey-level std over the image range below this is LOW_CONTRAST;
          0 = off (max_sigma_px decides, docs/dic.md) [1]'
      max_sigma_px:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: Points whose predicted random error of u or v exceeds this are LOW_CONTRAST (docs/dic.md)
          [px]
      consistency_sigmas:
        type: number
        exclusiveMinimum: 0
        default: 5.0
        description: An OK point off its neighbours' prediction by more than this many predicted sigmas
          is INCONSISTENT [1]
      min_subset_px:
        type: integer
        minimum: 5
        default: 11
        description: Subsets shrink at mask edges and image borders down to this size [px]; odd
      face_mask:
        type: boolean
        default: true
        description: Correlate only pixels on the beam face (manifest height and origin); subsets shrink
          at the faces (no unit)
      reference_update_every:
        type: integer
        minimum: 0
        default: 0
        description: Frames between reference-image updates; 0 = always correlate to the first frame [frames]
      restart_every_frames:
        type: integer
        minimum: 0
        default: 0
        description: Warm starts are dropped every this many frames (a fresh integer search); 0 = never
          [frames]
      frames_per_chunk:
        type: integer
        minimum: 0
        default: 0
        description: 'Frames per DIC job (runtime: results do not depend on it); 0 = one job per test;
          else a multiple of restart_every_frames [frames]'
  strain:
    type: object
    description: "Strain from displacement and midspan profiles (docs/design.md \xA74.4)."
    additionalProperties: false
    properties:
      window_points:
        type: integer
        minimum: 3
        default: 9
        description: 'Local affine strain fit window: N x N grid points, N odd (paper: 9) [1]; odd'
      measure:
        type: string
        enum:
        - small
        - green-lagrange
        default: small
        description: Strain measure (no unit)
      min_valid_fraction:
        type: number
        maximum: 1
        exclusiveMinimum: 0
        default: 0.5
        description: Fraction of the strain window that must hold valid points, else NaN and a flag [1]
      band_mm:
        type: number
        exclusiveMinimum: 0
        default: 20.0
        description: Width along the beam axis of the midspan band averaged into profiles [mm]
      flat_sigma:
        type: number
        minimum: 0
        default: 3.0
        description: Neutral axis undefined (NaN + FLAT_PROFILE) when the exx(Y) slope is below this many
          standard deviations [1]
      min_slope_per_mm:
        type: number
        minimum: 0
        default: 2.5e-06
        description: Neutral axis undefined when the exx(Y) slope magnitude is below this, whatever the
          noise [1/mm]
      mask_edge_subsets:
        type: boolean
        default: true
        description: Exclude DIC points whose subset reaches past the beam face edges (+-height/2 about
          the specimen origin) (no unit)
  stiffness:
    type: object
    description: EI_i and EI_p fits from load-displacement logs and DIC moment-curvature (Table II).
    additionalProperties: false
    properties:
      measured_at:
        type: string
        enum:
        - load_point
        - midspan
        default: load_point
        description: 'Where the logged displacement is measured: crosshead = load_point (no unit)'
      window_mm:
        type: number
        exclusiveMinimum: 0
        default: 3.0
        description: Sliding-window width for the initial stiffness EI_i [mm]
      plastic_fraction:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.5
        description: EI_p is the least-squares slope over this last fraction of the loading branch [1]
      max_plastic_ratio:
        type: number
        maximum: 1
        exclusiveMinimum: 0
        default: 0.8
        description: EI_p is NaN with NOT_REACHED when its slope is at least this fraction of the initial
          slope [1]
      mk_window_fraction:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.5
        default: 0.08
        description: Moment-curvature EI_i window as a fraction of the curvature range [1]
      mk_min_frames:
        type: integer
        minimum: 4
        default: 6
        description: Fewer usable DIC frames give NaN with TOO_FEW_POINTS for the moment-curvature EI
          [frames]
  models:
    type: object
    description: "VPPB and JC-p model options (Sec. III-IV; docs/design.md \xA74.6)."
    additionalProperties: false
    properties:
      vppb_n_nodes:
        type: integer
        minimum: 8
        default: 200
        description: VPPB trapezoid integration nodes along the half span [1]
      q_star_source:
        type: string
        enum:
        - table
        - mohr-coulomb
        default: table
        description: 'Source of the splitting strength q*: Table IV or Eqs. 13/14 (no unit)'
      jcp_solver:
        type: string
        enum:
        - fibre
        - fe
        default: fibre
        description: JC-p structural solver (no unit)
      jcp_n_fibres:
        type: integer
        minimum: 10
        default: 200
        description: JC-p fibre count through the height [1]
      jcp_mesh_mm:
        type: number
        minimum: 0.2
        maximum: 20.0
        default: 3.0
        description: 'JC-p FE element size (paper: 3 mm) [mm]'
      jcp_prestress:
        type: boolean
        default: false
        description: 'Treat the vacuum as a hydrostatic prestress in JC-p: a sensitivity case (docs/jcp.md)
          (no unit)'
      jcp_transition_pc_kPa:
        type: number
        minimum: 0.0
        default: 0.0
        description: 'JC-p branch transition band: mean compressive stress of the full compression radius
          (0 and pt = 0: Eq. 32 as printed; pc + pt below the band''s stability limit 2 (R- - R+)/3 is
          warned; docs/jcp.md) [kPa]'
      jcp_transition_pt_kPa:
        type: number
        minimum: 0.0
        default: 0.0
        description: 'JC-p branch transition band: mean tensile stress of the full tension radius [kPa]'
      jcp_fe_viscosity_s:
        type: number
        minimum: 0.0
        default: 1.0
        description: 'JC-p FE: Duvaut-Lions relaxation time at materially unstable points (pseudo-time
          = travel / 10 mm/min; 0: inviscid, the curve may end at a fold; docs/jcp.md) [s]'
      n_curve_points:
        type: integer
        minimum: 2
        default: 200
        description: Displacement points of each model curve [1]
  report:
    type: object
    description: "Eq. 30 error report (Table VI; docs/design.md \xA74.7)."
    additionalProperties: false
    properties:
      threshold_mm:
        type: number
        minimum: 0
        default: 2.0
        description: Eq. 30 errors start at max(threshold_mm, displacement at the threshold fraction of
          peak load) [mm]
      threshold_fraction_of_peak:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.1
        description: Fraction of the test's peak load that starts the error curve [1]
      n_grid_points:
        type: integer
        minimum: 2
        default: 100
        description: Points of the common displacement grid for Eq. 30 [1]
required:
- campaign
