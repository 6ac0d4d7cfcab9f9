uvms_scenario: 1
