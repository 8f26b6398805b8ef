"""The preparation stages' reports: one small dataclass per stage (stages), whose
`summary()` gives the keys it adds to the sample's summary."""
from dataclasses import asdict, dataclass


class Report:
    def summary(self):
        return asdict(self)


@dataclass
class PlaceReport(Report):
    preset: str
    seed: int
    n_clumps: int
    n_spheres: int
    spheres_per_clump: object
    place_seconds: float


@dataclass
class GrowthReport(Report):
    growth_plate_released: bool
    growth_steps: int
    growth_seconds: float
    growth_held: int


@dataclass
class CompactionReport(Report):
    steps: int
    seconds: float
    settled: bool
    unit_weight_kN_per_m3: float
    porosity: float

    def summary(self):
        return dict(compaction_steps=self.steps, compaction_seconds=self.seconds, compaction_settled=self.settled,
                    compacted_unit_weight_kN_per_m3=self.unit_weight_kN_per_m3, compacted_porosity=self.porosity)


@dataclass
class GuardsReport(Report):
    steps: int
    seconds: float
    guards_removed_settled: bool
    unit_weight_kN_per_m3: float
    porosity: float

    def summary(self):
        return dict(guards_removed_settled=self.guards_removed_settled)


@dataclass
class RestoreReport(Report):
    steps: int
    seconds: float
    small_grain_mass_scaling: bool
    mass_scaling: dict
    stiffness_factor: float

    def summary(self):
        return dict(small_grain_mass_scaling=self.small_grain_mass_scaling, **self.mass_scaling,
                    stiffness_factor=self.stiffness_factor)


@dataclass
class ReleaseReport(Report):
    steps: int
    seconds: float
    grid_mass_scale: float
    grains_timestep_s: float
    grid_true_timestep_s: float
    timestep_after_release_s: float

    def summary(self):
        return {k: v for k, v in asdict(self).items() if k not in ("steps", "seconds")}


@dataclass
class FrictionReport(Report):
    friction_on_steps: int
    friction_on_settled: bool


@dataclass
class RelaxReport(Report):
    relax_steps: int
    relax_seconds: float
    relaxed_plate_stress_kPa: float
    relaxed_mean_stress_kPa: float
    relaxed_base_stress_kPa: float
    relaxed_kinetic_energy_M_g_d50: float
    unbalanced_force: float
    unit_weight_kN_per_m3: float
    porosity: float
    sample_height_m: float
    target_unit_weight_kN_per_m3: float
    target_solid_fraction: float
    max_grain_speed_m_s: float
    timestep_s: float
