# An object of a class the database does not have (line 6).
table_size_m: [1.2, 0.8]
objects:
  - class: salt_box
    position_m: [0.0, 0.0, 0.07]
  - class: flux_capacitor
    position_m: [0.2, 0.0, 0.05]
