"""Physical constants and defaults, each with its source. The only place such numbers live.

Sources
-------
[paper]   Mohammadzadeh Gonabadi et al., "Design and evaluation of a bilateral semi-rigid
          exoskeleton to assist hip motion" (the specification of hipexo).
[Brockway] Brockway 1987, Hum. Nutr. Clin. Nutr. 41:463-471.
[PM]      Peronnet & Massicotte 1991, Can. J. Sport Sci. 16:23-29 (table of nonprotein RQ).
[Weir]    Weir 1949, J. Physiol. 109:1-9.
[Selinger] Selinger & Donelan 2014, J. Appl. Physiol. 117:1406-1415 (tau ~ 42 s).
[Browning] Browning et al. 2007, Med. Sci. Sports Exerc. 39:515-525 (~1 %/kg added mass).
[Donelan] Donelan, Kram & Kuo 2002, J. Biomech. 35:117-124 (individual limb method).
[Tukey]   Tukey 1977, Exploratory Data Analysis (median +- 1.5 IQR).
[choice]  a hipexo choice where the paper is silent, documented in docs/.
[calibrated] fitted to the paper's tuning results (§3.1, Fig. 4) by
          `python -m hipexo.tuning.calibrate`, seed 0 (docs/tuning.md).
"""

# --- labelling ---------------------------------------------------------------------------
#: Written into every artefact the twin or a virtual participant produces [choice].
SIMULATED_LABEL = "SIMULATED DATA (hipexo digital twin), not a measurement"

# --- physics -----------------------------------------------------------------------------
GRAVITY_M_PER_S2 = 9.80665  # standard gravity (CGPM 1901)

# --- device [paper §2.1, §2.2, §2.4] -----------------------------------------------------
LEVER_ARM_M = 0.10  # assumed torque arm of the extension cable about the hip [paper §2.2]
SOFTWARE_FUSE_N = 300.0  # motor stops when load-cell force exceeds this [paper §2.1]
EXO_MASS_KG = 5.77  # added to the pelvis in OpenSim [paper §2.4]
CONTROL_RATE_HZ = 1000.0  # GRF and controller rate [paper §2.2]
CONTROL_DT_S = 1.0 / CONTROL_RATE_HZ

# --- optimised device and default condition [paper §3.1, §3.2] ---------------------------
SPRING_STIFFNESS_N_PER_M = 4438.0
KP = 95.0
KI = 0.0
KD = 0.0
ONSET_PCT = 90.0
PEAK_PCT = 17.0
END_PCT = 44.6
MAGNITUDE_NM_PER_KG = 0.11
BODY_MASS_KG = 65.3  # cohort mean [paper §2.4]

# --- tuning grids [paper §3.1] ------------------------------------------------------------
SPRING_SWEEP_RANGE_N_PER_M = (892.0, 30000.0)  # nine springs
KP_SWEEP_RANGE = (10.0, 110.0)
KI_SWEEP_RANGE = (0.0, 0.025)
KD_SWEEP_RANGE = (0.0, 0.2)

# --- stride-phase estimation [choice, DESIGN §4] -----------------------------------------
HEEL_STRIKE_ON_N = 50.0
HEEL_STRIKE_OFF_N = 20.0
HEEL_STRIKE_MIN_OFF_S = 0.100
STRIDE_AVERAGE_COUNT = 3
STRIDE_MIN_S = 0.6
STRIDE_MAX_S = 2.0
STRIDE_ACCEPT_RATIO = (0.75, 1.25)
STRIDE_TIMEOUT_RATIO = 1.3  # zero torque when no heel strike within 1.3 T_est
PRETENSION_N = 5.0  # keep the cable taut [choice]

# --- safety [paper §2.1, choice] -----------------------------------------------------------
LOAD_CELL_STALE_S = 0.005
HEARTBEAT_TIMEOUT_S = 0.200
DERIVATIVE_FILTER_HZ = 30.0

# --- protocol [paper §2.4] -----------------------------------------------------------------
END_TIMING_LEVELS_PCT = (21.0, 28.0, 35.0, 42.0, 49.0)  # five levels 21-49 % [paper]; even spacing [choice]
MAGNITUDE_LEVELS_NM_PER_KG = (0.06, 0.12)
STANDING_REST_S = 300.0
WARMUP_S = 1200.0
LONG_TRIAL_S = 300.0
SHORT_TRIAL_S = 120.0
BLOCK_REST_S = 600.0
N_BLOCKS = 3

# --- cohort [paper §2.4] -------------------------------------------------------------------
COHORT_N = 10
COHORT_MASS_KG = (65.3, 13.1)  # mean, SD
COHORT_HEIGHT_M = (1.66, 0.08)

# --- metabolics ----------------------------------------------------------------------------
# Energy per litre of gas, W per (mL/s) = kJ/L: P = a VO2 + b VCO2.
BROCKWAY_VO2 = 16.58  # [Brockway]
BROCKWAY_VCO2 = 4.51
PERONNET_VO2 = 16.89  # [PM]
PERONNET_VCO2 = 4.84
WEIR_VO2 = 3.941 * 4.184  # 3.941 kcal/L x 4.184 kJ/kcal = 16.489 [Weir]
WEIR_VCO2 = 1.106 * 4.184  # 1.106 kcal/L x 4.184 kJ/kcal = 4.628 [Weir]
METABOLIC_TAU_S = 42.0  # [Selinger]
STEADY_STATE_WINDOW_S = 120.0  # final two minutes [paper §2.4]
RER_FLAG = 1.0
# Stages of a breath-by-breath recording (analysis/stages.py) [choice]: without workload columns,
# a change of level is a 60-s block mean differing from the previous block by > 10 % of the
# median level (block means of ~20 breaths scatter by ~3 %), twice in a row
STAGE_BLOCK_S = 60.0
STAGE_SHIFT_FRACTION = 0.10
ADDED_MASS_COST_PER_KG = 0.01  # fractional increase per kg [Browning]
MUSCLE_EFFICIENCY_POSITIVE = 0.25  # [choice, Margaria 1968]
MUSCLE_EFFICIENCY_NEGATIVE = -1.20  # [choice, Margaria 1968]
RER_WINDOW_S = 30.0  # RER flagged over consecutive 30-s windows, not single breaths [choice]
MIN_BREATHS_FIT = 5  # fewest breaths the exponential fit accepts [choice]
TAU_FIT_BOUNDS_S = (5.0, 300.0)  # search range when tau is fitted [choice]
# Breath-by-breath generator for virtual participants [DESIGN §5, choice]
BREATH_INTERVAL_S = 3.0  # mean breath interval, ~20 breaths/min walking
BREATH_INTERVAL_CV = 0.20  # log-normal jitter of the interval
BREATH_NOISE_CV = 0.04  # white noise per breath, fraction of the level [calibrated, issue 10 block]
BREATH_RER_NOISE_CV = 0.03  # extra independent VCO2 noise (RER scatter per breath)
BREATH_DRIFT_CV = 0.002  # slow drift (Ornstein-Uhlenbeck), SD as fraction of level [calibrated]
BREATH_DRIFT_TAU_S = 300.0  # drift correlation time
SIMULATED_RER = 0.85

# --- biomechanics [paper §2.4] -------------------------------------------------------------
GRF_CUTOFF_HZ = 6.0
GRF_CONTACT_N = 20.0
STRIDE_POINTS = 101
OUTLIER_IQR_FACTOR = 1.5  # [Tukey]
GRF_FILTER_ORDER = 3  # per pass, forward+backward, no cutoff correction [OpenSim Signal::LowpassIIR]
OUTLIER_MAX_OUTSIDE_FRACTION = 0.30  # stride removed when outside the band > 30 % of it [choice, docs/biomechanics.md]
EVENT_MIN_PHASE_S = 0.10  # contact/swing shorter than this is merged away (debounce) [choice]
# IK marker error [OpenSim: "Simulation with OpenSim - Best Practices", IK: maximum marker error
# below 2-4 cm, RMS below 2 cm]; the absurd limit: markers that do not belong to the trial [choice]
IK_MARKER_RMS_WARN_M = 0.02
IK_MARKER_MAX_WARN_M = 0.04
IK_MARKER_RMS_ABSURD_M = 0.10
# Plate offsets (analysis/plate_offsets.py) [choice]: the unloaded band is the lowest 5 % of a
# plate's force range; read only from >= 0.1 s of it and when the plate carries >= 100 N
# (a fraction of any body weight, far above plate noise) besides
UNLOADED_BAND_FRACTION = 0.05
MIN_UNLOADED_S = 0.1
MIN_LOAD_RANGE_N = 100.0
# Belt speed from the centre of pressure (analysis/belt_speed.py) [choice]: a treadmill recorded
# in the lab frame when the COP moves backwards at >= 0.2 m/s (median over single support);
# the speed is the 5th percentile of its backward velocity (the COP dwells on the foot there)
COP_TREADMILL_MIN_M_PER_S = 0.2
COP_SPEED_PERCENTILE = 5.0
COP_DERIVATIVE_WINDOW_S = 0.1  # Savitzky-Golay window for the COP velocity
BURST_MIN_WORK_FRACTION = 0.02  # ILM lobes below 2 % of a stride's |work| merge into neighbours [choice]

# --- controller and twin [paper §2.1-2.2, choice; "seed" = starting value, calibrated later] ---
# SI gain = GAIN_SCALE x device gain, for Kp (m/s per N), Ki (m/s per N s), Kd (m/s per N/s).
# Twin physics calibrated to the paper's tuning sweeps (docs/tuning.md; design seeds in brackets).
GAIN_SCALE = 5.5e-4  # [calibrated; seed 5e-4]: Kp 95 -> 0.052 m/s per N
MOTOR_V_MAX_M_PER_S = 0.6  # cable velocity limit of the off-board motor [seed]
MOTOR_A_MAX_M_PER_S2 = 40.0  # acceleration limit [seed]
MOTOR_TAU_S = 0.0203  # velocity-servo first-order lag [calibrated; seed 0.010]
MOTOR_DELAY_S = 0.0196  # transport delay command -> motion (tether, I/O, drive) [calibrated; seed 0.003]
MOTOR_DELAY_LINE_TICKS = 128  # the twin's delay line: a power of two, its ring index wraps with a mask [choice]
CABLE_STIFFNESS_N_PER_M = 20700.0  # Bowden cable incl. sheath, motor side of its friction [calibrated; seed 60000]
# Wearer interface (soft tissue, cuffs, the semi-rigid frame settling on the body; paper §4):
# stiffness TISSUE_STIFFNESS + TISSUE_STIFFENING x stretch (a toe region; Yandell et al. 2017
# measured a stiffening suit-body interface), in series with creep k y + c dy/dt = F.
TISSUE_STIFFNESS_N_PER_M = 1070.0  # at zero force [calibrated; seed 15000, linear]
TISSUE_STIFFENING_N_PER_M2 = 28500.0  # stiffness rise per m of stretch [calibrated]
CREEP_STIFFNESS_N_PER_M = 1280.0  # creep (Kelvin-Voigt) stiffness [calibrated; inf = none]
CREEP_TIME_S = 0.207  # creep time constant c / k [calibrated; soft tissue relaxes in ~0.1-1 s]
# Capstan exponent mu x wrap angle of the Bowden sheath: efficiency exp(-0.446) = 64 %, inside
# the range reported for Bowden transmissions (Schiele et al. 2006; Kesner et al. 2011) [calibrated]
SHEATH_MU_WRAP = 0.446
LOAD_CELL_NOISE_N = 1.07  # white noise SD, ~0.1 % of a 1 kN cell [calibrated; seed 0.5]
LOAD_CELL_BIAS_N = 0.2  # zero offset [choice]
LOAD_CELL_RANGE_N = (-50.0, 1000.0)  # plausible readings; outside = sensor fault [choice]
FLEXION_SPRING_NM_PER_RAD = 3.0  # passive flexion springs [choice: paper gives no data]
FLEXION_SPRING_SLACK_RAD = 0.70  # springs taut below ~40 deg flexion, all through walking [choice]
STRIDE_RESET_AFTER = 3  # consecutive rejected strides that restart T_est [choice]
HEARTBEAT_PERIOD_S = 0.050  # remote-stop heartbeat interval in the twin [choice]
# Normative walking for the twin (1.25 m/s treadmill walking)
STRIDE_TIME_S = 1.10  # [Winter 1991, The Biomechanics and Motor Control of Human Gait]
STRIDE_TIME_CV = 0.02  # stride-to-stride variability [Hausdorff 2005, J. NeuroEng. Rehabil. 2:19]
STANCE_FRACTION = 0.62  # [Perry 1992, Gait Analysis]
HIP_FLEXION_AT_HS_DEG = 25.0  # [Winter 1991]
HIP_EXTENSION_PEAK_DEG = -15.0  # near 50 % stride [Winter 1991]
GRF_NOISE_N = 1.0  # force-plate noise SD [choice]

# --- virtual participants and the virtual study [DESIGN §5, paper §2.4/§3.2; choice] --------
REST_METABOLIC_W_PER_KG = 1.4  # standing rest [DESIGN §5]
NET_WALKING_W_PER_KG = 2.7  # No-Exo net walking at 1.25 m/s [DESIGN §5]
PARTICIPANT_METABOLIC_CV = 0.10  # between-participant SD of rest and walking cost [choice]
HEIGHT_MASS_CORRELATION = 0.6  # cohort draws of height and mass [choice]
EMPIRICAL_MAG_TIM_PCT = -1.68  # change vs Power-Off per (Nm/kg x % stride) [paper §3.2, Fig. 5]
BEST_REDUCTION_VS_POWER_OFF = 0.091  # best condition 9.1 % below Power-Off [paper §3.2]
NO_EXO_BELOW_BEST = 0.048  # No-Exo 4.8 % below the best condition [paper §3.2]
# Power-Off over No-Exo implied by the two numbers above: 1 / (0.952 x 0.909) - 1 = +15.6 %
POWER_OFF_PENALTY = 1.0 / ((1.0 - NO_EXO_BELOW_BEST) * (1.0 - BEST_REDUCTION_VS_POWER_OFF)) - 1.0
PARTICIPANT_INTERCEPT_SD_PCT = 10.0  # random intercept of the change vs Power-Off [choice]
TRIAL_NOISE_SD_PCT = 3.0  # trial-to-trial noise of the steady metabolic power [choice]
# with breath noise these give ~12 % SD of the change in a condition (paper: 9.1 +- 12.5 %)
BELT_SPEED_M_PER_S = 1.25  # treadmill speed of the normative walker [choice, Winter 1991]
FORE_AFT_PEAK_BW = 0.20  # braking/propulsive GRF peaks, fraction of body weight [Winter 1991]
MEDIOLATERAL_GRF_FRACTION = 0.05  # medial GRF / vertical GRF in stance [Winter 1991]
STEP_WIDTH_M = 0.12  # lateral distance between the feet's COP lines [choice]
FOOT_LENGTH_M = 0.25  # COP travel heel to toe over stance [choice]
BIOMECH_WINDOW_S = 30.0  # GRF/moments/exo force kept for the final 30 s of each trial [choice]
STUDY_WORKERS = 2  # processes running trials in parallel [choice]

# --- real-time runtime [choice, docs/runtime.md] -------------------------------------------
RAMP_DOWN_S = 0.5  # a clean stop fades assistance out over this long, then stops the motor
DEVICE_LOST_S = 0.5  # a run ends when the device has sent no frame for this long
DEVICE_COMMAND_TIMEOUT_S = 0.020  # a bridged device stops its motor without commands this long (20 commands of a 1 kHz host) [issue 21]
LOG_FLUSH_INTERVAL_S = 0.050  # log writer period: a killed run loses at most ~this (goal 100 ms)

# --- control: fail-safe checks of issue 16 [choice, docs/control.md] ---------------------------
# A heartbeat stamped after the tick's own time is impossible on one clock; one tick of slack
# covers a heartbeat and a tick read from the same clock within the same tick.
HEARTBEAT_FUTURE_TOLERANCE_S = 0.001
# --- control: cross-checks between signals (issue 21) [docs/control.md "Cross-checks"] ---------
# The load cell against the chain model driven by the motor's encoder and the hip angle
# (hipexo.control.crosscheck). Tolerance |measured - predicted| <= abs + rel x predicted for
# more than a few ticks; chosen from the residual under model error (the twin's interface,
# creep, friction and spring off by the factors in docs/control.md, none of them the default
# twin), measured with `python scripts/crosscheck_margins.py` [choice, measured].
CROSSCHECK_ABS_N = 25.0
CROSSCHECK_REL = 0.30
CROSSCHECK_TICKS = 5  # 5 ms: above the 2-tick force spikes of a noisy cable, below 20 ms [choice]
# The chain model's cable-length offset (donning, strap slip, creep the model misses) follows
# the load cell slowly and at a bounded rate: a frozen or mis-scaled reading makes the motor
# move hundreds of mm/s, which the offset cannot follow [choice].
CROSSCHECK_OFFSET_TIME_S = 2.0
CROSSCHECK_OFFSET_RATE_M_PER_S = 0.010
CROSSCHECK_TAUT_N = PRETENSION_N  # the model starts once the cable is taut ...
# ... and no more than lightly loaded. A cable found loaded (a motor held still while the hip
# flexed) carries a history the model cannot know: the sheath's friction holding tension on
# one side and the interface's creep. A start at 69 N read 25 N as 0 N half a second later; the
# controller lowers a loaded cable to its pretension, so the model starts on the way down [choice].
CROSSCHECK_START_MAX_N = 3.0 * CROSSCHECK_TAUT_N
# A reading frozen bit for bit over 10 fresh samples while the stretch moved 1 mm (1-3 N at the
# paper's spring; a live 1 kN cell's noise alone is ~1 N SD) [choice]
FREEZE_SAMPLES = 10
FREEZE_TRAVEL_M = 0.001
# The command at its limit while the force does not answer: a frozen, unplugged or broken
# load cell, or a broken cable, whatever the model. 30 mm of stretch at the softest spring of
# the paper's sweep (892 N/m, in series: ~600 N/m) carries ~18 N; a rise of 5 N is 5 x the
# load cell's noise [choice].
SATURATION_FRACTION = 0.9
SATURATION_TRAVEL_M = 0.030
SATURATION_RISE_N = 5.0
# Before the chain model has started the cable may be slack: a motor held still while the
# wearer walks (a device idle before the run, a bridge serving before the host connects) leaves
# it slack by up to r x the hip's range, the cable taut at one end of it. The walking hip moves
# ~40 deg at 1.25 m/s (Winter 1991), more when walking faster: 50 deg, 87 mm at the 10 cm lever,
# allowed on top of the 30 mm. Its cost, with a load cell unplugged from the start, is the
# tension the motor builds unseen: docs/control.md [choice].
SATURATION_SLACK_HIP_RANGE_DEG = 50.0
# Wiring before arming: at a leg's heel strike its hip is near its most flexed (~+25 deg of a
# ~40 deg range; Winter 1991, Perry 1992), the other hip near its most extended. A heel strike
# in the lower half of the hip's range, N strides in a row, refuses to arm (channels swapped or a
# hip angle with the wrong sign); a hip moving less than 10 deg per stride is not walking [choice].
WIRING_Q_MIN = 0.5
WIRING_MIN_RANGE_DEG = 10.0
# Desired torque may change per tick by at most this factor x the profile's own steepest slope
# (plus its fades): a heel strike earlier than the estimate resets the phase, and the step to
# the new phase's torque is spread over ticks instead of arriving in one [choice].
TORQUE_STEP_FACTOR = 1.25
# One rule for what a profile may ask: peak desired cable force, the flexion springs' share at
# the most extended hip of walking included, at most the fuse minus this margin. 30 N is ~3x
# the paper's within-stride tracking RMSE (1.06 Nm / 0.10 m = 10.6 N) [paper §3.1; choice].
PROFILE_FUSE_MARGIN_N = 30.0
PROFILE_CHECK_HIP_DEG = -20.0  # most extended hip of walking, 5 deg past Winter's -15 [choice]
# Stride bounds are compared with this slack: interpolated heel-strike times are sums of
# floating-point ticks, and a steady 2.000 s stride must not fall outside [0.6, 2.0] s [choice].
STRIDE_BOUND_TOL_S = 1e-6
# --- study recordings: compact HDF5 resolution per signal kind [choice, docs/study.md] -------
# Stored as integer counts x resolution (hipexo.io.logfile compact logs), like a DAQ's ADC
# counts; each resolution lies 100x or more below the signal's noise or its sensor's resolution
# (GRF_NOISE_N 1 N, load-cell noise ~1 N, encoder ~1e-4 rad, velocity noise ~1e-3 m/s).
RECORDING_RESOLUTION = {
    "force_n": 0.01,  # GRF and load-cell force, N
    "torque_nm": 1e-3,  # exo torques and hip moments, Nm (load-cell noise x lever ~0.1 Nm)
    "cop_m": 1e-5,  # centre of pressure, m
    "angle_rad": 1e-5,  # hip angle, rad
    "velocity_m_per_s": 1e-5,  # motor velocity command, m/s
    "stride_pct": 1e-4,  # % of stride
}
RECORDING_FORMATS = ("h5",)  # the study's default: compact HDF5; "mot", "sto" add OpenSim text
# --- bad input: path bounds and plausibility ranges [issue 15; sources per line] ------------
# Largest file a reader opens: a 1 kHz run log of 24 h (~30 signals x 8 B x 86.4e6 rows ~ 21 GB)
# is larger, but no reader here keeps more than a few hours; 8 GB keeps /dev/zero-like inputs
# and mistakes out while every real recording fits [choice].
MAX_INPUT_FILE_BYTES = 8_000_000_000
MAX_TEXT_FILE_BYTES = 2_000_000_000  # text tables are read into memory whole [choice]
MAX_CONFIG_FILE_BYTES = 10_000_000  # a config or study.json is a few kB [choice]
MAX_SESSION_MEMORY_BYTES = 4_000_000_000  # a run's shared block and twin tables [choice]
MAX_SESSION_DURATION_S = 24 * 3600.0  # longest `run` / `emulate` (a day of walking) [choice]
MIN_GRF_CUTOFF_HZ = 0.5  # below the ~0.9 Hz stride frequency a low-pass removes the gait [choice]
MAX_TIME_SCALE = 10.0  # `study --time-scale`: at most 10x the paper's durations [choice]
# Round 2 [issue 26, choice unless a source is named]:
MAX_PARTICIPANTS = 1000  # `participants --n`, `study --participants`: a cohort table, not a census
SEED_RANGE = (0, 2**63 - 1)  # numpy's SeedSequence takes any int >= 0; 2^63-1 fits every int64 field
#: `optimize --gas-timeout-s`: a breath-by-breath export grows every 2-6 s (one breath, plus the
#: analyser's write interval), so a shorter timeout stops healthy sessions; beyond 10 min the
#: wearer walks unmeasured for longer than a bout.
OPTIMIZE_GAS_TIMEOUT_RANGE_S = (5.0, 600.0)
OPTIMIZE_BUDGET_MIN_RANGE = (1.0, 24 * 60.0)  # `optimize --budget-min`: at most a day of walking
#: Largest OpenSim XML (model, setup, external loads) hipexo hands to OpenSim: the largest model in
#: opensim-org/opensim-models (RajagopalLaiUhlrich2023.osim) is 0.92 MB, its largest XML 3.1 MB.
MAX_OPENSIM_XML_BYTES = 64_000_000
#: Deepest element nesting of an OpenSim XML: 14 in every .osim and .xml of opensim-org/opensim-
#: models (247 files); OpenSim's own parser recurses and dies by SIGSEGV near 10^5.
MAX_OPENSIM_XML_DEPTH = 64
MAX_KEY_FILE_BYTES = 4096  # a bridge key file holds 64 hex digits (or 16-1024 raw bytes)
#: Console request bodies: a profile request is ~100 bytes of flat JSON.
CONSOLE_MAX_BODY_BYTES = 16_384
CONSOLE_MAX_BODY_DEPTH = 4
CONSOLE_MAX_INT_DIGITS = 20  # every number the console takes fits a float; 10^400 does not
CONSOLE_LOGGED_BODY_CHARS = 200  # a refused body is recorded cut to this, with its size
# Physical ranges a walking recording must fall in; outside = wrong units, axis or column.
PLAUSIBLE_BELT_SPEED_M_PER_S = (0.0, 10.0)  # treadmill walking 0.5-2 m/s; sprint ~10 m/s [choice]
PLAUSIBLE_BODY_MASS_KG = (20.0, 250.0)  # adults and older children; the paper's cohort 65 +- 13 kg [choice]
# Whole-body VO2: rest ~3.5 mL/kg/min (250 mL/min at 70 kg) to elite VO2max ~6-7 L/min
# [Bassett & Howley 2000, Med. Sci. Sports Exerc. 32:70-84]; the median breath of a file.
PLAUSIBLE_VO2_ML_PER_MIN = (50.0, 8000.0)
PLAUSIBLE_RER = (0.6, 1.5)  # fat 0.7, carbohydrate 1.0, heavy exercise to ~1.3 [PM]
# Gross metabolic power: standing rest ~1.2-1.5 W/kg, VO2max ~20-28 W/kg [Bassett & Howley 2000]
PLAUSIBLE_METABOLIC_W_PER_KG = (0.5, 30.0)
# Mean summed vertical GRF over whole strides / body weight: 1 on level ground (momentum), plus
# the exoskeleton's mass on the belts (5.77 kg on 65 kg: 1.09) [paper §2.4; choice of margin]
PLAUSIBLE_MEAN_GRF_BW = (0.7, 1.5)
PLAUSIBLE_STANCE_FRACTION = (0.3, 0.85)  # walking ~0.62 [Perry 1992], running ~0.35 [choice]
# Peak |hip moment| per kg: ~1 Nm/kg walking [Winter 1991], ~3 Nm/kg sprinting [choice: 5]
PLAUSIBLE_HIP_MOMENT_NM_PER_KG = 5.0
# |Work| of one limb-power burst per stride and kg: ~0.1-0.5 J/kg walking [Donelan 2002]
PLAUSIBLE_WORK_PER_STRIDE_J_PER_KG = 5.0
LBF_N = 4.4482216152605  # newtons per pound-force (exact by definition)
# --- first day with a lab's own files (issue 13) [choice, docs/metabolics.md, docs/your-data.md]
# An exponential asymptote from a trial shorter than 2 tau (84 s at tau 42 s) is mostly
# extrapolation (less than 86 % of the change observed; a 2-min condition is 2.9 tau); fewer
# than ~20 breaths leave a noisy fit. Below either the estimate is still given, with a warning.
SHORT_TRIAL_TAU_MULTIPLE = 2.0
SHORT_TRIAL_MIN_BREATHS = 20
# --- landscape participants (issue 10, DESIGN §13) -------------------------------------------
# [Galle2017] Galle et al. 2017, J. NeuroEng. Rehabil. 14:35 (quadratic metabolic landscape in
#             actuation timing around each person's optimum).
# [Zhang2017] Zhang et al. 2017, Science 356:1280-1284 (human-in-the-loop optimisation: optimal
#             parameters differ between people; mean reduction 24 %); bout-length error table
#             from its data as re-analysed by [Martin & Collins].
# [Brockhoff2010] Brockhoff, Auger, Hansen, Arnold & Hohm 2010, PPSN XI: mirrored sampling
#             and sequential selection in evolution strategies (~0.16 lambda mirrored is optimal).
# [Ding2018]  Ding et al. 2018, Sci. Robot. 3:eaar5438 (hip extension HILO, -17.4 %).
# [Poggensee2021] Poggensee & Collins 2021, Sci. Robot. 6:eabf1078 (about 109 min of assisted
#             walking to expertise; benefit and optimal torque grow with exposure).
#: Deliverable search box: timings in % stride, magnitude in Nm/kg. Timing: every point is a
#: valid profile (rise >= 1 %, rise + fall <= 99 %). Magnitude: the 300 N fuse through 0.10 m
#: allows 0.33 Nm/kg at 91.5 kg (cohort mean + 2 SD); on the calibrated twin the motor's speed
#: limit caps the delivered peak at ~0.20 (65 kg) / 0.16 (91.5 kg) Nm/kg with the paper's
#: sharp 27.6 %-fall profile and at ~0.28-0.32 Nm/kg with a 38 %-fall profile (measured with
#: `python scripts/deliverable_magnitude.py`, docs/study.md) [choice, measured on the twin].
LANDSCAPE_BOUNDS: dict[str, tuple[float, float]] = {
    "onset_pct": (70.0, 100.0),
    "peak_pct": (5.0, 35.0),
    "end_pct": (35.0, 69.0),
    "magnitude_nm_per_kg": (0.0, 0.30),
}
#: Population mean and between-person SD of each person's fully adapted optimum. Peak and end
#: SD ~6-7 % and onset the widest [Zhang2017]; the draws are kept 2-4 % (0.04 Nm/kg) inside
#: LANDSCAPE_BOUNDS (truncated normal) [choice]. Means: end and depth were chosen so the
#: cohort's mean response on the paper's grid reproduces its plane -1.68 Mag x Tim [planted].
LANDSCAPE_OPTIMUM_MEAN = {"onset_pct": 85.0, "peak_pct": 22.0, "end_pct": 58.0,
                          "magnitude_nm_per_kg": 0.19}
LANDSCAPE_OPTIMUM_SD = {"onset_pct": 10.0, "peak_pct": 6.5, "end_pct": 6.5,
                        "magnitude_nm_per_kg": 0.04}
LANDSCAPE_OPTIMUM_MARGIN = {"onset_pct": 2.0, "peak_pct": 2.0, "end_pct": 4.0,
                            "magnitude_nm_per_kg": 0.04}
#: Gaussian widths (SD, % stride) of the timing landscape, quadratic in the log near the optimum
#: [Galle2017, choice]; per person x log-normal (CV below).
LANDSCAPE_TIMING_WIDTH_PCT = {"onset_pct": 25.0, "peak_pct": 12.0, "end_pct": 32.0}
LANDSCAPE_WIDTH_CV = 0.20
#: Peak and end past the person's optimum (torque held into swing): width x this [choice].
LANDSCAPE_LATE_WIDTH_FRACTION = 0.5
#: Depth: uncapped reduction at the optimum, fully adapted, % of Power-Off; log-normal across
#: people [planted: mean set so the grid plane comes out at -1.68; CV gives, with the
#: intercept, a between-person SD of the change ~10-12 %, Zhang2017/paper 9.1 +- 12.5 %].
LANDSCAPE_DEPTH_PCT = 26.0
LANDSCAPE_DEPTH_CV = 0.35
LANDSCAPE_INTERCEPT_SD_PCT = 7.0  # person's offset of any powered condition vs Power-Off [choice]
LANDSCAPE_INTERCEPT_ONSET_NM_PER_KG = 0.02  # the offset fades in over the first ~0.02 Nm/kg [choice]
#: Adaptation [Poggensee2021]: benefit = depth x (naive + (1 - naive)(1 - exp(-t / tau))),
#: tau = 109 min / 3 (95 % of expertise after 109 min), per person x log-normal CV 0.3; the
#: magnitude optimum grows from 0.75 x its adapted value with the same time constant [choice].
LANDSCAPE_NAIVE_FRACTION = 0.4
LANDSCAPE_TRAINING_TAU_S = 109.0 * 60.0 / 3.0
LANDSCAPE_TRAINING_TAU_CV = 0.3
LANDSCAPE_NAIVE_MAGNITUDE_FRACTION = 0.75
#: Efficiency cap: the reduction never exceeds the delivered positive exo work (both legs) /
#: 0.25 (MUSCLE_EFFICIENCY_POSITIVE); soft minimum with this exponent [choice].
LANDSCAPE_CAP_SHARPNESS = 8.0
#: The paper's best grid condition [paper §3.2] (onset and peak of the optimised profile).
PAPER_BEST_PROFILE = {"onset_pct": 90.0, "peak_pct": 17.0, "end_pct": 44.6,
                      "magnitude_nm_per_kg": 0.11}
#: Published mean absolute error of the steady-state estimate vs bout length, %, from 1-s
#: bouts of the Zhang 2017 data [Martin & Collins re-analysis, as quoted in issue 10].
BOUT_ERROR_TABLE_PCT = {0.5: 31.0, 1.0: 10.0, 2.0: 4.5, 3.0: 2.0, 4.0: 1.0}
#: Breath realism [choice, calibrated by simulation to BOUT_ERROR_TABLE_PCT with
#: `python scripts/bout_error_table.py` (docs/study.md)]: each transition's true time constant
#: is log-normal around the estimator's 42 s (between-person and between-transition
#: variability of VO2 kinetics, Selinger & Donelan 2014 report a range), with median
#: 42 s x BREATH_TAU_MEDIAN_RATIO, plus an early fast component (below); the fixed-tau fit of
#: short step-up bouts is then biased high, as published. The breath noise (BREATH_NOISE_CV
#: 0.04, BREATH_DRIFT_CV 0.002 above) sets the long-bout error (1 % at 4 min).
BREATH_TAU_CV = 0.20
BREATH_TAU_MEDIAN_RATIO = 1.12
BREATH_FAST_FRACTION = 0.38  # share of each step in an early fast component [choice]
BREATH_FAST_TAU_S = 10.0  # its time constant (cardiodynamic phase I lasts ~15-20 s) [choice]
# --- human-in-the-loop optimisation [DESIGN §14; choice unless a source is named] -----------
# Search bounds: the participant model's deliverable box (an onset bound above 100 would wrap
# past heel strike; the rise from onset to peak wraps at 100 % in this box already).
OPTIMIZE_BOUNDS = LANDSCAPE_BOUNDS
OPTIMIZE_MIN_SPAN_PCT = 4.0  # rise and fall each at least this long (the paper's shortest fall: 21-17 %)
OPTIMIZE_BOUT_S = 180.0  # fixed bout length [measured: leave-one-family-out, scripts/optimize_lofo.py; Ding 2018, Zhang 2017 used 2 min]
OPTIMIZE_ADAPTIVE_BOUT_S = (60.0, 180.0)  # adaptive bouts: shortest and longest [Martin & Collins]
OPTIMIZE_BASELINE_S = 120.0  # Power-Off bout that opens a session (the reference of the change; 2 min: ~1.5 % SE)
OPTIMIZE_REMEASURE_EVERY = 4  # re-measure the incumbent after every this many new candidates
OPTIMIZE_GRID_BOUT_S = 240.0  # the paper's grid baseline: ten 4-minute conditions [issue 11]
#: initial CMA-ES step, fraction of each parameter's range [measured: leave-one-family-out over
#: 0.15, 0.2, 0.25 (Zhang 2017's quarter, the pycma peer's) and 0.33, scripts/optimize_lofo.py]
OPTIMIZE_CMA_SIGMA0 = 0.2
OPTIMIZE_ZHANG_SIGMA0 = 0.25  # the pycma peer's initial step, fraction of each range [Zhang 2017: ~1/4]
OPTIMIZE_BO_INITIAL = 5  # quasi-random (Sobol) evaluations before the GP proposes
#: hipexo's default optimiser and adaptation handling, chosen by leave-one-family-out over
#: the participant families (`python scripts/optimize_lofo.py`, docs/optimize.md) [measured].
OPTIMIZE_DEFAULT_OPTIMIZER = "cma"
OPTIMIZE_ADAPTATION = "none"
OPTIMIZE_CMA_INCUMBENT = "mean"  # CMA-ES's recommendation: the distribution mean (Zhang 2017), not the best estimate
#: CMA-ES's mirrored sampling: "all" (the generation is pairs m +- sigma y: 4 of 8), "pycma"
#: (its own count, ~0.16 x population [Brockhoff2010]: 2 of 8) or "none" [measured: LOFO]
OPTIMIZE_CMA_MIRRORS = "all"
#: CMA-ES's first mean: "centre" (of the search box) or "paper" (the paper's best condition,
#: `ProfileParams()`: end 44.6 %, 0.11 Nm/kg, onset 90 %, peak 17 %) [measured: LOFO]
OPTIMIZE_CMA_START = "centre"
OPTIMIZE_GAS_TIMEOUT_S = 30.0  # a gas-export file that has not grown for this long: safe stop
#: The paper's biomechanics models (§3.2, eq. 3-5; Mag Nm/kg, Tim %): the walker's response
#: to assistance is built to reproduce their assistance terms [planted, twin.gait_kinetics].
PAPER_HIP_MOMENT_MAG_TIM = -0.011  # Nm/kg per (Nm/kg %); intercept 0.361 Nm/kg
PAPER_PRELOAD_MAG_TIM2 = 0.001  # W/kg per (Nm/kg %^2); intercept -1.759 W/kg
PAPER_PUSH_OFF_MAG = 3.470  # W/kg per Nm/kg; intercept 1.873 W/kg
PAPER_PUSH_OFF_MAG_TIM = -0.114  # W/kg per (Nm/kg %)
#: Virtual study walkers: the mid-stance valley of each belt's vertical GRF is this much (body
#: weights) deeper than the generator's ~0.83, i.e. ~0.7 BW, inside the normal range at
#: 1.25 m/s [Winter 1991, choice]; it gives the preload burst room to shrink under assistance.
WALKER_VALLEY_BW = 0.15
# --- console and lab streams [choice, docs/console.md] -------------------------------------
CONSOLE_PORT = 8770  # default port of `hipexo run --console` (loopback)
CONSOLE_SEND_HZ = 50.0  # WebSocket messages per second to each browser
CONSOLE_DECIMATE = 10  # every 10th log row: the page and the LSL outlet get 100 Hz
CONSOLE_WINDOW_S = 6.0  # seconds of signal the page shows (about five strides)
#: Profile parameters the console may set, (low, high): the paper's tuning space (onset at the
#: heel strike region, peak in early stance, end before toe off; its magnitudes 0.06-0.12 Nm/kg
#: with margin); a request outside them is refused (HTTP 422), never clamped.
CONSOLE_PROFILE_BOUNDS = {
    "onset_pct": (70.0, 100.0),
    "peak_pct": (5.0, 40.0),
    "end_pct": (20.0, 60.0),
    "magnitude_nm_per_kg": (0.0, 0.20),
}
BRIDGE_KEY_ENV = "HIPEXO_BRIDGE_KEY"  # environment variable holding the UDP bridge key (hex)
BRIDGE_HELLO_FLOOD_MAX = 64  # datagrams a bridge end drains per tick: a flood cannot stall it
BRIDGE_SESSION_IDLE_S = 0.5  # a bound host silent this long frees the device for a new HELLO
CONSOLE_RT_PRIORITY = 5  # SCHED_FIFO of the console where allowed: below the writer and loop
# --- optimize: the drift model of the magnitude optimum (issue 11, docs/optimize.md) ----------
#: Training time constant of the drift model: ~109 min of assisted walking to expertise
#: (95 %) [Poggensee2021], tau = 109/3 min. The naive fraction of the magnitude optimum has no
#: published value: the participant model's population value [choice; planted on the twin].
OPTIMIZE_DRIFT_TAU_S = 109.0 * 60.0 / 3.0
OPTIMIZE_DRIFT_NAIVE_MAGNITUDE_FRACTION = 0.75
#: Bayesian optimisation with the population prior searches its Gaussian widened this many
#: times (between-person SD x 2: a person 2 SD from the mean is inside 1 SD of the search) [choice].
OPTIMIZE_BO_PRIOR_WIDTH_SD = 2.0
# --- rigs: real drives and lab streams [issue 25, docs/hardware.md] --------------------------
#: The longest drive watchdog a rig may run with: after `kill -9` of hipexo the drive's own
#: watchdog must stop the motor within this [issue 25]. It is also the default: shorter
#: timeouts trip on the multi-ms stalls a general-purpose kernel shows now and then
#: (docs/runtime.md) [choice].
RIG_WATCHDOG_MAX_S = 0.050
#: A drive silent this long is latched as faulted and every command is zero from then on:
#: four 1 kHz frames missed, so latch and zero command come at the next tick, within 5 ms of
#: its last frame [choice, issue 25: <= 5 ms]; three tripped on the drive simulators' own
#: stalls on a loaded 2-core machine.
RIG_DRIVE_SILENT_S = 0.004
#: The longest silence limit a rig file may set (`bus.silent_s`): for an adapter whose USB
#: link delivers frames in bursts; past this the drive's own watchdog (<= 50 ms) is near and
#: the limit no longer guards anything the watchdog does not [choice].
RIG_DRIVE_SILENT_MAX_S = 0.020
#: How long connecting a rig may wait for a drive to confirm closed-loop control [choice].
RIG_START_TIMEOUT_S = 2.0
#: A configuration request (SDO read/write, register query) is answered within this [choice].
RIG_REQUEST_TIMEOUT_S = 0.2
#: ODrive cyclic messages hipexo configures: encoder estimates every 1 ms (the loop's rate),
#: the heartbeat (axis state and errors) every 10 ms [ODrive CAN protocol, "Cyclic Messages"].
ODRIVE_ENCODER_RATE_MS = 1
ODRIVE_HEARTBEAT_RATE_MS = 10
#: `rig check`'s no-load velocity step: cable speed and length of the step [choice: a slow,
#: short step a slack cable on the bench takes safely].
RIG_CHECK_STEP_M_PER_S = 0.05
RIG_CHECK_STEP_S = 0.3
#: `rig check` listens this long to measure a stream's rate and latest value [choice].
RIG_CHECK_LISTEN_S = 0.5
#: Receive frames a rig drains per tick: a babbling bus cannot hold the loop up [choice].
RIG_DRAIN_MAX = 64
