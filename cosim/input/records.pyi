"""The typed records of the scenario and study files, for editors and type checkers.

Generated from the schemas by `python -m cosim.record_stubs` (do not edit by hand: a test checks that
it is up to date). At run time the classes are made by components.io.schema.record_class in the
modules that declare the schemas; cosim/input/records.py finds them by name.
"""

from dataclasses import dataclass
from typing import Any

@dataclass(frozen=True)
class ContactSettingsCurving:
    """the steady-state curving this case comes from (written by `cosim bogie-squeal`); null: none. Not used by the
    physics: `cosim mitigate --lever friction` re-solves it at each friction, so that the creepages follow (a
    record of cosim.input.scenario)
    """
    scenario: str
    """the curving scenario file (absolute, as the study read it)"""
    overrides: dict[str, Any]
    """the overrides the study gave that curving (PATH: VALUE), curve.friction apart"""
    contact: str
    """which contact of the leading bogie this case is"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsWheelContactPositionM:
    """contact position relative to the body's nominal contact point (a record of cosim.input.scenario)"""
    lateral: float
    """[m] lateral offset ly of the contact from the nominal point"""
    vertical: float
    """[m] vertical offset lz of the contact from the nominal point"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsWheel:
    """the wheel (a record of cosim.input.scenario)"""
    definition: str
    """modal wheel definition: a shipped file name (`cosim wheels` lists them) or a path relative to the scenario
    (given by --set: relative to the current folder; your own wheel: docs/own-wheel.md)
    """
    side: str
    """left mirrors the right-hand definition"""
    contact_position_m: ContactSettingsWheelContactPositionM
    """contact position relative to the body's nominal contact point"""
    damping_factor: float
    """damping treatment: factor on the flexible modes' damping ratios (1e-3 to 1e4: beyond, every ratio is ~0 or
    over-critical)
    """
    damping_cap: float | None
    """treated ratios are not raised above this"""
    damping_applies_to: str
    """modes the damping factor acts on (flexible: not rigid, not axle)"""
    flexible_modeshape_factor: float
    """sensitivity studies: flexible modes' modeshapes times this"""
    fmu: str | None
    """an FMU file to use as the wheel block instead of the one built from the definition (relative to the
    scenario; given by --set: to the current folder)
    """
    fmu_parameters: dict[str, Any]
    """parameter values for that FMU, by its variable names"""
    fmu_variables: dict[str, Any]
    """role -> the FMU's variable name (roles of docs/fmu-interface.md), for FMUs with their own names; units are
    converted from the FMU's declarations
    """
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsRailContactPositionM:
    """contact position relative to the body's nominal contact point (a record of cosim.input.scenario)"""
    lateral: float
    """[m] lateral offset ly of the contact from the nominal point"""
    vertical: float
    """[m] vertical offset lz of the contact from the nominal point"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsRail:
    """the rail (a record of cosim.input.scenario)"""
    definition: str | None
    """rail definition (kind rational or modal), as wheel.definition; null = rigid rail"""
    contact_position_m: ContactSettingsRailContactPositionM
    """contact position relative to the body's nominal contact point"""
    fmu: str | None
    """an FMU file to use as the rail block instead of the one built from the definition"""
    fmu_parameters: dict[str, Any]
    """parameter values for that FMU"""
    fmu_variables: dict[str, Any]
    """role -> the FMU's variable name"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactSemiAxesM:
    """contact ellipse at N0 (a record of cosim.input.scenario)"""
    a: float
    """[m] along the rolling direction (10 um to 0.1 m)"""
    b: float
    """[m] lateral (10 um to 0.1 m)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactCreepages:
    """steady creepages in the squeal-model convention (docs/conventions.md) (a record of cosim.input.scenario)"""
    longitudinal: float
    """gamma10 (rail - wheel)"""
    lateral: float
    """gamma20 (rail - wheel)"""
    spin_per_m: float
    """[1/m] gamma60"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactFriction:
    """falling friction law (Eqs 2.28-2.29) (a record of cosim.input.scenario)"""
    mu0: float
    """Coulomb coefficient"""
    falling_ratio: float
    """lambda of Eq 2.29"""
    saturation_coefficient: float
    """kappa of Eq 2.28 (a creepage: at most 1)"""
    variant: str
    """how the falling law enters (docs/friction.md)"""
    spin_in_resultant: bool
    """include sqrt(ab) gamma6 in |gamma| of the weighting"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactMaterial:
    """steel (defaults of Table C-1: G = 79 GPa, nu = 0.27) (a record of cosim.input.scenario)"""
    shear_modulus_Pa: float
    """[Pa] 1 MPa (rubber) to 1 TPa (beyond diamond)"""
    poisson_ratio: float
    youngs_modulus_Pa: float | None
    """[Pa] for the Hertz stiffness; null = 2 G (1 + nu)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactFastsim:
    """FASTSIM grid and traction bound (a record of cosim.input.scenario)"""
    nx: int
    """cells along the rolling direction"""
    ny: int
    """strips across"""
    bound: str
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactCreepCoefficients:
    """Kalker's coefficients to use instead of the table (e.g. those of Table C-1); null = Kalker's table for the
    ellipse and Poisson's ratio (a record of cosim.input.scenario)
    """
    C11: float
    """Kalker's table: 2.5 to 20"""
    C22: float
    C23: float
    C33: float | None
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactSecondPatchSemiAxesM:
    """contact ellipse at N0 (a record of cosim.input.scenario)"""
    a: float
    """[m] along the rolling direction (10 um to 0.1 m)"""
    b: float
    """[m] lateral (10 um to 0.1 m)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactSecondPatchCreepages:
    """steady creepages in the squeal-model convention (docs/conventions.md) (a record of cosim.input.scenario)"""
    longitudinal: float
    """gamma10 (rail - wheel)"""
    lateral: float
    """gamma20 (rail - wheel)"""
    spin_per_m: float
    """[1/m] gamma60"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactSecondPatchWheelContactPositionM:
    """contact position relative to the body's nominal contact point (a record of cosim.input.scenario)"""
    lateral: float
    """[m] lateral offset ly of the contact from the nominal point"""
    vertical: float
    """[m] vertical offset lz of the contact from the nominal point"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactSecondPatchRailContactPositionM:
    """contact position relative to the body's nominal contact point (a record of cosim.input.scenario)"""
    lateral: float
    """[m] lateral offset ly of the contact from the nominal point"""
    vertical: float
    """[m] vertical offset lz of the contact from the nominal point"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContactSecondPatch:
    """two-point contact (tread and flange): the wheel's second contact patch, its own load, equivalent ellipse,
    contact angle, creepages and positions on the wheel and the rail (relative to their nominal points);
    friction law, steel and FASTSIM settings as the main contact. Both patches excite the wheel and the rail
    through their point and cross mobilities, in `cosim stability` and in the time domain (docs/contact-
    patches.md, 'Two-point contact in the squeal model'; native wheel and rail blocks). null: one contact (a
    record of cosim.input.scenario)
    """
    normal_load_N: float
    """[N] steady normal load N0 (at most 1 MN: a wheel carries about 100 kN)"""
    semi_axes_m: ContactSettingsContactSecondPatchSemiAxesM
    """contact ellipse at N0"""
    hertz_stiffness_N_m: float | None
    """[N/m] linearised contact stiffness k_H (1e3 to 1e12 N/m; steel wheels about 1e9); null = from the ellipse
    (Hertz)
    """
    contact_angle_deg: float
    """[deg] rotation of the contact plane about the rolling direction"""
    creepages: ContactSettingsContactSecondPatchCreepages
    """steady creepages in the squeal-model convention (docs/conventions.md)"""
    wheel_contact_position_m: ContactSettingsContactSecondPatchWheelContactPositionM
    """contact position relative to the body's nominal contact point"""
    rail_contact_position_m: ContactSettingsContactSecondPatchRailContactPositionM
    """contact position relative to the body's nominal contact point"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsContact:
    """the contact (a record of cosim.input.scenario)"""
    normal_load_N: float
    """[N] steady normal load N0 (at most 1 MN: a wheel carries about 100 kN)"""
    rolling_speed_m_s: float
    """[m/s] rolling speed V0 (at most 150 m/s: the rail speed record is 160 m/s)"""
    semi_axes_m: ContactSettingsContactSemiAxesM
    """contact ellipse at N0"""
    hertz_stiffness_N_m: float | None
    """[N/m] linearised contact stiffness k_H (1e3 to 1e12 N/m; steel wheels about 1e9); null = from the ellipse
    (Hertz)
    """
    contact_angle_deg: float
    """[deg] rotation of the contact plane about the rolling direction"""
    creepages: ContactSettingsContactCreepages
    """steady creepages in the squeal-model convention (docs/conventions.md)"""
    friction: ContactSettingsContactFriction
    """falling friction law (Eqs 2.28-2.29)"""
    material: ContactSettingsContactMaterial
    """steel (defaults of Table C-1: G = 79 GPa, nu = 0.27)"""
    fastsim: ContactSettingsContactFastsim
    """FASTSIM grid and traction bound"""
    creep_model: str
    creep_coefficients: ContactSettingsContactCreepCoefficients | None
    """Kalker's coefficients to use instead of the table (e.g. those of Table C-1); null = Kalker's table for the
    ellipse and Poisson's ratio
    """
    slip_rule: str
    """FASTSIM slip rule (docs/friction.md)"""
    ellipse_scaling: str
    """semi-axes follow the load as N^(1/3), or stay fixed"""
    second_patch: ContactSettingsContactSecondPatch | None
    """two-point contact (tread and flange): the wheel's second contact patch, its own load, equivalent ellipse,
    contact angle, creepages and positions on the wheel and the rail (relative to their nominal points);
    friction law, steel and FASTSIM settings as the main contact. Both patches excite the wheel and the rail
    through their point and cross mobilities, in `cosim stability` and in the time domain (docs/contact-
    patches.md, 'Two-point contact in the squeal model'; native wheel and rail blocks). null: one contact
    """
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsFrequency:
    """frequency-domain settings (a record of cosim.input.scenario)"""
    range_hz: tuple[float, ...]
    """[Hz] at most 100 kHz: five times the audible range"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsTimeDomainDisturbance:
    """a short force pulse that starts the self-excited vibration from the steady state (a record of
    cosim.input.scenario)
    """
    target: str
    """input that receives the force pulse"""
    value: float
    """[N] pulse height (at most 1 MN either way, as the normal load)"""
    start_s: float
    """[s] at most the longest run (100 s)"""
    duration_s: float
    """[s]"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsTimeDomainInitialConditions:
    """the fields of ContactSettingsTimeDomainInitialConditions (a record of cosim.input.scenario)"""
    lateral_displacement_m: float
    """[m] within 0.1 m, the flangeway"""
    lateral_creepage: float
    """total lateral creepage at t = 0"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsTimeDomainLimitCycle:
    """steady amplitude: the half peak-to-peak values of consecutive windows within the tolerance of their mean
    (windows of them for the detector's onset; over the spectrum's last_s to stop a run until: limit_cycle) (a
    record of cosim.input.scenario)
    """
    window_s: float
    """[s] 0.1 ms (two samples) to the longest run"""
    windows: int
    tolerance: float
    max_modulation: float
    """a run until: limit_cycle also stops on a modulated limit cycle (a beat, a slow wander): window peaks within
    this of their mean, and their means over three blocks of half the spectrum's last_s within the tolerance; 0:
    only a steady amplitude stops it
    """
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsTimeDomainSpectrum:
    """spectra of the last part of the run, rectangular windows (Section 5.7.2.1) (a record of
    cosim.input.scenario)
    """
    last_s: float
    """[s] 0.1 ms to the longest run"""
    window_s: float
    """[s] 0.1 ms to the longest run"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsTimeDomain:
    """time-domain settings of `cosim run` (a record of cosim.input.scenario)"""
    duration_s: float
    """[s] simulated time of a run `until: duration`"""
    until: str
    """duration: run duration_s; limit_cycle: run until the vibration has saturated (its amplitude steady to
    limit_cycle.tolerance over the spectrum's last_s, from which the levels are taken) or died out, at most
    max_duration_s
    """
    max_duration_s: float
    """[s] the longest run `until: limit_cycle` (at most 100 s, as duration_s)"""
    time_step_s: float
    """[s] RK4 step (Case 1: the amplitude is 5 % low at 2e-5 s, converged to 1e-5 at 1e-5 s)"""
    output_interval_s: float
    """[s] recording interval (a multiple of the step for RK4)"""
    integrator: str
    rtol: float
    """adaptive integrators only"""
    atol: float
    """adaptive integrators only"""
    blocks: Any
    """fmu: the FMUs (built into the user's cache folder); native: the native blocks (the fast path); or per block,
    e.g. {wheel: fmu, rail: native, contact: native} (a third-party wheel FMU with our fast rail and contact)
    """
    start: str
    """pulse: the steady state kicked by the disturbance pulse (the thesis' runs); after_linear_growth: that pulse
    run started where its linear growth has brought the first unstable mode to start_sliding_fraction of the
    steady sliding, the state from the linearised loop (a network study's default; cosim/analyses/run_start.py)
    """
    start_sliding_fraction: float
    """start: after_linear_growth: the sliding-velocity amplitude the first unstable mode has at the start, a
    fraction of the steady |gamma0| V0 (at most a half: inside the linear range of the creep curve)
    """
    disturbance: ContactSettingsTimeDomainDisturbance
    """a short force pulse that starts the self-excited vibration from the steady state"""
    initial_conditions: tuple[ContactSettingsTimeDomainInitialConditions, ...]
    """phase-plane runs from given initial states (single-mode wheel, Figures 4-5 to 4-8)"""
    limit_cycle: ContactSettingsTimeDomainLimitCycle
    """steady amplitude: the half peak-to-peak values of consecutive windows within the tolerance of their mean
    (windows of them for the detector's onset; over the spectrum's last_s to stop a run until: limit_cycle)
    """
    max_velocity_m_s: float
    """[m/s] divergence guard: a structure velocity beyond this stops the run (at most 1 km/s, well past any
    vibration)
    """
    spectrum: ContactSettingsTimeDomainSpectrum
    """spectra of the last part of the run, rectangular windows (Section 5.7.2.1)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsAcousticsPassBy:
    """a pass-by heard at the receiver distance (docs/sound.md) (a record of cosim.input.scenario)"""
    enabled: bool
    """write sound_passby.wav: the limit cycle passing the receiver at the rolling speed (Doppler, spreading)"""
    duration_s: float
    """[s] length of the pass-by, the closest approach in the middle"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsAcoustics:
    """wheel sound radiation (Appendix G) (a record of cosim.input.scenario)"""
    distance_m: float
    """[m] receiver distance (7.5 m; 1 m for the twin-disc rig; 1 cm to 10 km)"""
    angle_deg: float
    """[deg] receiver direction from the axle axis (dipole directivity of axial modes)"""
    directivity: bool
    """true: dipole directivity 10 lg(3 cos^2 angle) for axial modes (Eq G.20); false: point source without
    directivity (the thesis' parametric and bogie studies, Section 5.7.2.3)
    """
    wheel_radius_m: float
    """[m] 1 cm (a model) to 5 m"""
    hub_radius_m: float
    """[m]"""
    tyre_width_m: float
    """[m]"""
    axial_mean_square_ratio: float
    """web/tyre mean-square axial velocity over the contact's (Eq G.6)"""
    radial_mean_square_ratio: float
    """tread mean-square radial velocity over the contact's (Eq G.8)"""
    radiation_ratio: str
    """radiation-ratio model (components/acoustics/radiation.py): the approximation; 1 for every mode (upper
    bound); the approximation an octave later
    """
    pass_by: ContactSettingsAcousticsPassBy
    """a pass-by heard at the receiver distance (docs/sound.md)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsCurve:
    """settings of `cosim friction`, the friction characteristic (a record of cosim.input.scenario)"""
    direction: str
    max_creepage: float | None
    """upper end of the creepage axis (default 0.03, 3/m for spin; at most 100, the largest spin creepage in 1/m)"""
    points: int
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettingsVariants:
    """the fields of ContactSettingsVariants (a record of cosim.input.scenario)"""
    name: str
    set: dict[str, Any]
    """overrides PATH: VALUE"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class ContactSettings:
    """the fields of ContactSettings (a record of cosim.input.scenario)"""
    title: str
    """what the scenario is"""
    source: str
    """where its parameters come from (thesis table, section)"""
    description: str
    """free text"""
    kind: str
    """scenario kind"""
    curving: ContactSettingsCurving | None
    """the steady-state curving this case comes from (written by `cosim bogie-squeal`); null: none. Not used by the
    physics: `cosim mitigate --lever friction` re-solves it at each friction, so that the creepages follow
    """
    wheel: ContactSettingsWheel
    """the wheel"""
    rail: ContactSettingsRail
    """the rail"""
    contact: ContactSettingsContact
    """the contact"""
    frequency: ContactSettingsFrequency
    """frequency-domain settings"""
    time_domain: ContactSettingsTimeDomain
    """time-domain settings of `cosim run`"""
    acoustics: ContactSettingsAcoustics
    """wheel sound radiation (Appendix G)"""
    curve: ContactSettingsCurve
    """settings of `cosim friction`, the friction characteristic"""
    variants: tuple[ContactSettingsVariants, ...]
    """named variants (e.g. damping factors of Case 12), each a set of overrides"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class CurvingFieldsVehicle:
    """the 17-DOF vehicle (a record of cosim.input.curving)"""
    parameters: str
    """column of Table D-1 (components/data/vehicle_parameters.yaml)"""
    overrides: dict[str, Any]
    """parameter -> value (SI), e.g. the blanks of the Wickens column"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class CurvingFieldsCurve:
    """the curve (a record of cosim.input.curving)"""
    radius_m: float
    """[m] curve radius (right-hand curve; at most 100 km, practically straight)"""
    speed_m_s: float
    """[m/s] vehicle speed (at most 100 m/s)"""
    cant_deg: float
    """[deg] track cant"""
    friction: float
    """Coulomb friction coefficient mu0 (FASTSIM, no falling law)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class CurvingFieldsTrack:
    """profiles: S1002 wheel on UIC 60 unless measured ones are given (a record of cosim.input.curving)"""
    rail_inclination: float
    """rail inclination 1:N (20 in the thesis, 40 common)"""
    wheel_profile: str | None
    """measured wheel profile, a CSV, MiniProf .whl or SIMPACK .prw file relative to this file (formats and
    conventions: docs/contact-geometry.md, Measured profiles); null: S1002
    """
    rail_profile: str | None
    """measured rail head profile, a CSV, MiniProf .ban or SIMPACK .prr file relative to this file; null: UIC 60"""
    profile_smoothing_mm: float
    """[mm] cut-off wavelength of the smoothing spline of the measured profiles"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class CurvingFieldsContact:
    """wheel/rail contact model (a record of cosim.input.curving)"""
    model: str
    """non_hertzian: the contact patches of the profiles, tread and flange together (two-point contact;
    docs/contact-patches.md, Curving with the patches); hertz: one Hertz ellipse per wheel at the rigid contact
    point (Hertz-validity flags)
    """
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class CurvingFieldsIntegration:
    """solution (a record of cosim.input.curving)"""
    settle_s: float
    """[s] solver rk4 (and Newton's fallback): RK4 from rest before the Newton iteration to the steady state"""
    solver: str
    """newton: Newton's iteration on Eq 3.21 from the track centre, continued in the curve if needed, the RK4 path
    only as a fallback, said in the summary (no history; well under a second); rk4: RK4 from rest for settle_s,
    then Newton's iteration (Section 3.4), with the settling history plotted (Figures 3-17 and 3-20; a bogie
    study's curvings, for Figure 3-21). Both give the same steady state (docs/network.md)
    """
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class CurvingFields:
    """the fields of CurvingFields (a record of cosim.input.curving)"""
    title: str
    """what the scenario is"""
    source: str
    """where its parameters come from (thesis table, section)"""
    description: str
    """free text"""
    kind: str
    """scenario kind: curving"""
    vehicle: CurvingFieldsVehicle
    """the 17-DOF vehicle"""
    curve: CurvingFieldsCurve
    """the curve"""
    track: CurvingFieldsTrack
    """profiles: S1002 wheel on UIC 60 unless measured ones are given"""
    contact: CurvingFieldsContact
    """wheel/rail contact model"""
    integration: CurvingFieldsIntegration
    """solution"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class BogieStudyFieldsSqueal:
    """the squeal model of each contact (Section 7.3.1) (a record of cosim.input.bogie)"""
    wheel_definition: str
    """right-hand modal wheel (outer wheels use its mirror image)"""
    rail_definition: str | None
    """rail; null = rigid"""
    falling_ratio: float
    """lambda of Eq 2.29 (Section 7.3.1: 0.3)"""
    saturation_coefficient: float
    """kappa of Eq 2.28 (Section 7.3.1: 0.005)"""
    squeal_threshold_dBA: float
    """[dB(A)] a contact squeals when its time-domain SPL at 7.5 m exceeds this and the vibration does not decay
    (Table 7-4)
    """
    case_outputs: str
    """full: every contact case with its plots, report and arrays; compact: summary.json and NPZ arrays only (large
    studies, docs/cluster.md); summary: summary.json alone (no signals: the largest studies)
    """
    case_sounds: bool
    """write sound.wav (docs/sound.md) into the run folder of every squealing contact case"""
    skip_stable_time_domain: bool
    """skip a contact's time domain where the frequency domain finds no unstable mode (recorded in its row as
    skipped, with why); its verdict is then the frequency domain's, no squeal (a network study's default:
    docs/network.md)
    """
    run_start: str
    """how each contact's time domain starts (time_domain.start): pulse, the thesis' force pulse;
    after_linear_growth, that pulse run from where its linear growth has brought the first unstable mode to 5 %
    of the steady sliding (a network study's default: docs/network.md)
    """
    set: dict[str, Any]
    """overrides PATH: VALUE on every contact case (fields of a contact scenario, e.g. time_domain.duration_s)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class BogieStudyFieldsVariants:
    """the fields of BogieStudyFieldsVariants (a record of cosim.input.bogie)"""
    name: str
    frictions: tuple[float, ...] | None
    """friction levels it applies to (null: all)"""
    set: dict[str, Any]
    """overrides PATH: VALUE on the contact cases"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class BogieStudyFieldsExample:
    """the case drawn contact by contact (a record of cosim.input.bogie)"""
    curve: str | None
    """curving scenario of the bogie example figure (Figures 7-1/7-2); null: the first curve"""
    friction: float | None
    """its friction level; null: the first"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class BogieStudyFields:
    """the fields of BogieStudyFields (a record of cosim.input.bogie)"""
    title: str
    """what the study is"""
    source: str
    """where its parameters come from"""
    description: str
    """free text"""
    kind: str
    """scenario kind: bogie_squeal"""
    curves: tuple[str, ...]
    """curving scenarios (kind: curving), relative to this file"""
    frictions: tuple[float, ...]
    """Coulomb friction coefficients mu0 at which every curve is run (curving and squeal)"""
    contacts: tuple[str, ...]
    """the contacts of the leading bogie to analyse"""
    contacts_from: str
    """curving: the contacts of our steady-state curving of each curve; table: the contacts (creepages, N, a, b,
    delta, ly, lz per wheel) read from `contact_table` for each curve's radius, speed and friction, so that the
    squeal half of the pipeline runs on given contacts
    """
    contact_model: str
    """contacts_from curving: the curving's contact model (a curving scenario's contact.model, docs/contact-
    patches.md): non_hertzian, the patches of the half-space solution on the profiles (two-point contact), each
    wheel's squeal contact its patch of the largest normal force, as its equivalent ellipse, and its next most
    loaded patch as its second patch (contact.second_patch, in the stability and the time domain); hertz, one
    Hertz ellipse per wheel
    """
    curving_histories: bool
    """contacts_from curving: run each curving by the RK4 path from rest (its integration.solver rk4), whose
    settling histories draw Figure 3-21 and each curving's Figures 3-17 and 3-20; false: each curving scenario's
    own solver (default Newton, well under a second: a network study's choice). The steady states are the same
    """
    plots: bool
    """draw squeal_table.png, bogie_example.png and curving_comparison.png; false: the tables and the report
    without them (a network study's choice: it draws its own network.png)
    """
    contact_table: str | None
    """a curving-results file (kind: curving_results, the layout of components/data/thesis_curving_results.yaml)
    relative to this file; null: the thesis' Tables 7-1/7-2 shipped with the package
    """
    squeal: BogieStudyFieldsSqueal
    """the squeal model of each contact (Section 7.3.1)"""
    variants: tuple[BogieStudyFieldsVariants, ...]
    """e.g. wheel damping x10 / x50 (Table 7-5), falling ratio 0.1 (Table 7-6)"""
    example: BogieStudyFieldsExample
    """the case drawn contact by contact"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class NetworkFieldsVehicle:
    """the vehicle of every curve (a record of cosim.input.network)"""
    parameters: str
    """column of Table D-1 (components/data/vehicle_parameters.yaml)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class NetworkFieldsTrack:
    """the track of every curve without its own values in the CSV (a record of cosim.input.network)"""
    rail_inclination: float
    """rail inclination 1:N (20 in the thesis, 40 common)"""
    wheel_profile: str | None
    """measured wheel profile (CSV, .whl, .prw) of every curve without its own, relative to this file; null: S1002"""
    rail_profile: str | None
    """measured rail profile (CSV, .ban, .prr) of every curve without its own, relative to this file; null: UIC 60"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class NetworkFieldsSpeeds:
    """the fields of NetworkFieldsSpeeds (a record of cosim.input.network)"""
    line_speed_fraction: float | None
    """this fraction of each curve's line speed (speed_m_s)"""
    speed_m_s: float | None
    """[m/s] or this speed on every curve"""
    range_fraction: float | None
    """or this fraction of each curve's speed range: speed_min_m_s + f (speed_max_m_s - speed_min_m_s), columns of
    the curves' CSV
    """
    weight: float
    """the share of the traffic at this speed (normalised over the speeds)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class NetworkFieldsFrictions:
    """the fields of NetworkFieldsFrictions (a record of cosim.input.network)"""
    name: str
    """e.g. dry, humid, wet"""
    mu0: float
    """Coulomb friction coefficient of the curving and the squeal model"""
    probability: float
    """how often the line is in this state (the probabilities sum to 1)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class NetworkFieldsSqueal:
    """the squeal model of each contact (the bogie study's, Section 7.3.1) (a record of cosim.input.network)"""
    wheel_definition: str
    """right-hand modal wheel (outer wheels use its mirror image)"""
    rail_definition: str | None
    """rail; null = rigid"""
    falling_ratio: float
    """lambda of Eq 2.29 (Section 7.3.1: 0.3)"""
    saturation_coefficient: float
    """kappa of Eq 2.28 (Section 7.3.1: 0.005)"""
    squeal_threshold_dBA: float
    """[dB(A)] a contact squeals when its time-domain SPL at 7.5 m exceeds this and the vibration does not decay
    (Table 7-4)
    """
    case_outputs: str
    """summary (default for a network): summary.json alone per contact case (verdict, frequency, level); compact:
    with its NPZ arrays (eigenloci, signals); full: with their plots and reports
    """
    case_sounds: bool
    """write sound.wav (docs/sound.md) into the run folder of every squealing contact case"""
    skip_stable_time_domain: bool
    """skip a contact's time domain where the frequency domain finds no unstable mode (recorded as skipped, with
    why); the verdict is then the frequency domain's: no squeal
    """
    run_start: str
    """how each contact's time domain starts: after_linear_growth (default for a network), the pulse run from where
    its linear growth has brought the first unstable mode to 5 % of the steady sliding, which skips seconds of
    linear growth; pulse, the thesis' force pulse at t = 0 (cosim/analyses/run_start.py)
    """
    set: dict[str, Any]
    """overrides PATH: VALUE on every contact case (fields of a contact scenario, e.g. time_domain.duration_s)"""
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class NetworkFields:
    """the fields of NetworkFields (a record of cosim.input.network)"""
    title: str
    """what the study is"""
    source: str
    """where the line's data come from"""
    description: str
    """free text"""
    kind: str
    """scenario kind: network"""
    curves: str
    """the CSV of the line's curves (module doc of cosim/input/network.py: curve_id, radius_m, cant_deg, optional
    speed_m_s, rail_inclination, wheel_profile, rail_profile, length_m), relative to this file
    """
    vehicle: NetworkFieldsVehicle
    """the vehicle of every curve"""
    track: NetworkFieldsTrack
    """the track of every curve without its own values in the CSV"""
    speeds: tuple[NetworkFieldsSpeeds, ...]
    """the operating speeds (default: each curve's line speed); each sets one of line_speed_fraction, speed_m_s and
    range_fraction
    """
    frictions: tuple[NetworkFieldsFrictions, ...]
    """the friction states"""
    contacts: tuple[str, ...]
    """the contacts of the leading bogie to analyse"""
    contact_model: str
    """the curving's contact model (as a bogie study's contact_model)"""
    squeal: NetworkFieldsSqueal
    """the squeal model of each contact (the bogie study's, Section 7.3.1)"""
    mitigation: bool
    """also find, per squealing curve, the value of each of mitigation_levers that stops it
    (cosim/studies/network_mitigation.py: the threshold of `cosim mitigate` on each squealing wheel case,
    frequency domain)
    """
    mitigation_levers: tuple[str, ...]
    """with mitigation: damping (the wheels' damping factor), falling_ratio (a friction modifier), friction (a
    lower mu0, its curving re-solved: slow)
    """
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class SweepFieldsCases:
    """the fields of SweepFieldsCases (a record of cosim.input.sweep)"""
    name: str
    set: dict[str, Any]
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class SweepFieldsMap:
    """squeal-map axes (a record of cosim.input.sweep)"""
    x: str | None
    y: str | None
    def as_dict(self) -> dict[str, Any]: ...

@dataclass(frozen=True)
class SweepFields:
    """the fields of SweepFields (a record of cosim.input.sweep)"""
    title: str
    base: str
    """the base scenario, relative to the sweep file"""
    analyses: Any
    """list of stability, run, curve"""
    grid: dict[str, Any]
    """field path: list of values (all combinations)"""
    cases: tuple[SweepFieldsCases, ...]
    """named cases, each a set of overrides"""
    set: dict[str, Any]
    """overrides for every case"""
    map: SweepFieldsMap
    """squeal-map axes"""
    case_outputs: str
    """full: every case folder with its plots, report and arrays (NPZ, CSV, MAT); compact: summary.json and NPZ
    arrays only (large studies: about 1 MB and a few seconds less per case, docs/cluster.md)
    """
    case_sounds: bool
    """write sound.wav (docs/sound.md) into the run folder of every squealing case"""
    squeal_threshold_dBA: float
    """[dB(A)] a case with a run squeals above this SPL if it does not decay (cosim/analyses/verdict.py)"""
    def as_dict(self) -> dict[str, Any]: ...
