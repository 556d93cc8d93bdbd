# A position with two numbers (line 7).
table_size_m: [1.2, 0.8]
objects:
  - class: salt_box
    position_m: [0.0, 0.0, 0.07]
  - class: ham_tin
    position_m: [0.2, 0.0]
