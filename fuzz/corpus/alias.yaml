&a x: *a
