-- A product's outer pack size, as a product master (GS1 trade item measurements)
-- gives it: three sides in whole millimetres, in any order, or none when unknown.
-- The runner bounds what a bag can take off the table by the bagged item's
-- largest face (issue 11: a neighbour knocked off a pile during a bag).
ALTER TABLE products ADD COLUMN pack_a_mm INTEGER CHECK (pack_a_mm > 0);
ALTER TABLE products ADD COLUMN pack_b_mm INTEGER CHECK (pack_b_mm > 0);
ALTER TABLE products ADD COLUMN pack_c_mm INTEGER CHECK (pack_c_mm > 0);
