uvms_scenario: !!int 1
name: !!binary aGVsbG8=
