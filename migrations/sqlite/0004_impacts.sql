-- popsynth schema v4: giant impacts handed to SPH. One `impacts` row per SPH job: the impact
-- as the formation run met it, the collision model's prediction, the SPH outcome (filled when
-- the job is done) and its cost. `collisions` gains what the SPH policy did with each collision.
-- Masses in Earth masses, times in years unless stated.
CREATE TABLE impacts (
    id                INTEGER PRIMARY KEY,
    job_id            BIGINT NOT NULL UNIQUE REFERENCES jobs(id),  -- the SPH job
    parent_job_id     BIGINT NOT NULL REFERENCES jobs(id),         -- the formation job
    population_id     BIGINT REFERENCES populations(id),
    system_id         BIGINT NOT NULL REFERENCES systems(id),
    collision_key     BIGINT NOT NULL,   -- index of the collision among the system's N-body events
    mode              TEXT   NOT NULL,   -- record | resolve
    t                 DOUBLE PRECISION NOT NULL,  -- time of contact, yr
    target            TEXT   NOT NULL,
    impactor          TEXT   NOT NULL,
    m_target          DOUBLE PRECISION NOT NULL,  -- total masses, envelopes included
    m_impactor        DOUBLE PRECISION NOT NULL,
    env_target        DOUBLE PRECISION NOT NULL,  -- envelope masses
    env_impactor      DOUBLE PRECISION NOT NULL,
    gamma             DOUBLE PRECISION NOT NULL,
    v_ratio           DOUBLE PRECISION NOT NULL,  -- v_imp / v_esc at contact
    angle             DOUBLE PRECISION NOT NULL,  -- deg, 0 = head-on
    core_fraction     DOUBLE PRECISION NOT NULL,  -- of the solids handed to SPH
    materials         TEXT   NOT NULL,            -- core/mantle Tillotson names
    particles         BIGINT NOT NULL,
    duration_h        DOUBLE PRECISION NOT NULL,  -- simulated hours after contact
    scene             TEXT   NOT NULL,            -- the SPH scene TOML the job runs
    request           TEXT   NOT NULL,            -- the full request JSON (contact state etc.)
    pred_regime       TEXT   NOT NULL,            -- collision model: regime class
    pred_m_largest    DOUBLE PRECISION NOT NULL,
    pred_m_second     DOUBLE PRECISION NOT NULL,
    pred_debris       DOUBLE PRECISION NOT NULL,
    status            TEXT   NOT NULL DEFAULT 'queued',  -- queued | done | failed | cancelled
    regime            TEXT,                       -- SPH: regime class
    m_largest         DOUBLE PRECISION,
    m_second          DOUBLE PRECISION,
    core_fraction_largest DOUBLE PRECISION,
    core_fraction_second  DOUBLE PRECISION,
    env_largest       DOUBLE PRECISION,
    env_second        DOUBLE PRECISION,
    spin_period_largest_h DOUBLE PRECISION,       -- 2 pi I / |L|, I = 0.33 M R^2
    spin_period_second_h  DOUBLE PRECISION,
    disc_mass         DOUBLE PRECISION,           -- bound disc around the largest remnant
    escaping_mass     DOUBLE PRECISION,
    debris            DOUBLE PRECISION,           -- everything in no kept remnant
    time_after_contact_h DOUBLE PRECISION,
    n_particles_end   BIGINT,
    steps             BIGINT,
    particle_updates  DOUBLE PRECISION,
    wall_seconds      DOUBLE PRECISION,           -- summed over attempts
    cpu_seconds       DOUBLE PRECISION,
    updates_per_second DOUBLE PRECISION,          -- particle updates per wall second
    result            TEXT,                       -- the SPH run's result JSON
    error             TEXT,                       -- last error of a failed job
    applied           TEXT,                       -- resolve: sph | fallback (set when the parent resumes)
    UNIQUE (system_id, collision_key)
);
CREATE INDEX impacts_population ON impacts (population_id);
CREATE INDEX impacts_parent ON impacts (parent_job_id);

ALTER TABLE collisions ADD COLUMN sph_decision TEXT;  -- resolved | recorded | fallback | not_qualified
ALTER TABLE collisions ADD COLUMN sph_reason TEXT;
ALTER TABLE collisions ADD COLUMN sph_key BIGINT;     -- impacts.collision_key of the request
ALTER TABLE impacts ADD COLUMN snapshot TEXT;           -- final SPH snapshot (SWIFT layout), relative to the data directory
ALTER TABLE impacts ADD COLUMN snapshot_checksum TEXT;  -- CRC-32 of its bytes
