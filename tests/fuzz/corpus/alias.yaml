a: &a [1, 2, 3]
b: &b [*a, *a, *a, *a]
c: &c [*b, *b, *b, *b]
uvms_scenario: *c
