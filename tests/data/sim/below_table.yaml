# A tin sunk 2 cm into the table (line 4).
table_size_m: [1.2, 0.8]
objects:
  - class: ham_tin
    position_m: [0.0, 0.0, 0.0]
