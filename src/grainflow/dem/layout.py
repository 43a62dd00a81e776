"""Row layout of the engine's internal particle array ``pa`` (shape (NROW, N)).

One float64 row per per-particle quantity, so a cell sort permutes every
quantity with one gather.  Gear keeps the position and its first five time
derivatives (unscaled) for x, y and the rotation angle theta; velocity Verlet
uses rows 0 (position) and 1 (velocity) of each.
"""

X0, X1, X2, X3, X4, X5 = 0, 1, 2, 3, 4, 5
Y0, Y1, Y2, Y3, Y4, Y5 = 6, 7, 8, 9, 10, 11
T0, T1, T2, T3, T4, T5 = 12, 13, 14, 15, 16, 17
#: INVM of a plate grain is the inverse plate-side mass its contacts use in m_e
#: (see EngineSettings.plate_contact_mass), not necessarily 1 / MASS
RAD, MASS, INVM, INVI = 18, 19, 20, 21
FX, FY, TQ = 22, 23, 24          # contact force and torque of the last evaluation
XREF, YREF = 25, 26              # positions at the last neighbour-list build
OFFX, OFFY = 27, 28              # plate grains: offset from the plate origin
NROW = 29

#: plate control codes (x axis, y axis)
X_FIXED, X_FREE, X_VELOCITY, X_FORCE = 0, 1, 2, 3
Y_FIXED, Y_LOAD = 0, 1

#: integrator codes
VERLET, GEAR = 0, 1

#: status codes returned by the step loops (NOT_CONCURRENT: the threads of a
#: parallel region did not run at once, nothing was done)
OK, REBUILD, BLOWUP_NAN, BLOWUP_OVERLAP, NOT_CONCURRENT = 0, 1, 2, 3, 4

#: Gear fifth-order corrector coefficients for second-order ODEs (Allen & Tildesley)
GEAR_C = (3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0)
