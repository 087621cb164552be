-- arms_implicit.sql: the arms of arms.sql against the implicit_damping arm
-- (the same fills), to see which explicit dt agrees with it.
--   sqlite3 -markdown DB < docs/validation/arms_implicit.sql   (from the repository root)
.parameter set @ref_integrator 'implicit_damping'
.read docs/validation/arms.sql
