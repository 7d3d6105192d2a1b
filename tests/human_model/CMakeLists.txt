find_package(nlohmann_json REQUIRED)
exozero_add_test(NAME test_human_model
  SOURCES test_anthropometry.cpp test_muscles.cpp test_motor_control.cpp test_population.cpp test_posture.cpp test_movement.cpp test_human_chain.cpp test_arm_dynamics.cpp test_variability.cpp test_tendon.cpp
  LIBS exozero_human_model nlohmann_json::nlohmann_json)

# The `exozero human` subcommand end to end: JSON with the documented keys; a bad subject exits
# non-zero with one line naming it.
add_test(NAME cli_human_json COMMAND exozero human --subject sample:3:1 --json)
set_tests_properties(cli_human_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"elbow_moment_arm_90deg\"")
add_test(NAME cli_human_bad_subject COMMAND exozero human --subject male51)
set_tests_properties(cli_human_bad_subject PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_human_bad_subject_message COMMAND sh -c "$<TARGET_FILE:exozero> human --subject male51 2>&1; true")
set_tests_properties(cli_human_bad_subject_message PROPERTIES
  PASS_REGULAR_EXPRESSION "^exozero: error: unknown subject preset 'male51'")
# `exozero human --impedance`: the static impedance as JSON (a stable posture), and a bad posture
# is one line naming the option.
add_test(NAME cli_human_impedance_json COMMAND exozero human --subject female05 --impedance 0.5,0.3,0,1.57,0 --json)
set_tests_properties(cli_human_impedance_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"stable\": true")
add_test(NAME cli_human_impedance_bad_posture COMMAND sh -c "$<TARGET_FILE:exozero> human --impedance 0.5,0.3 2>&1; true")
set_tests_properties(cli_human_impedance_bad_posture PROPERTIES
  PASS_REGULAR_EXPRESSION "^exozero: error: --impedance")
# `exozero human --impedance --cocontraction C`: the same JSON keys at a level; a level outside
# [0, 1] is one line naming the option.
add_test(NAME cli_human_impedance_cocontraction_json
         COMMAND exozero human --subject male50 --impedance 0.5,0.3,0,1.57,0 --cocontraction 0.5 --json)
set_tests_properties(cli_human_impedance_cocontraction_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"joint_stiffness\".*\"stable\": true")
add_test(NAME cli_human_impedance_cocontraction_bad
         COMMAND sh -c "$<TARGET_FILE:exozero> human --impedance 0.5,0.3,0,1.57,0 --cocontraction 1.5 2>&1; true")
set_tests_properties(cli_human_impedance_cocontraction_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "^exozero: error: --cocontraction 1.5: expected a level in \\[0, 1\\]")
# The scenario keys: a level outside [0, 1] (a number, or an expression leaving the range during
# the run) is one error naming the key; a run with motor noise on is repeated bit for bit (the
# summary without its wall time), another seed gives another run, and the noise changes it.
add_test(NAME cli_scenario_cocontraction_bad
         COMMAND sh -c "$<TARGET_FILE:exozero> scenario check ${PROJECT_SOURCE_DIR}/scenarios/paper_scenario1.yaml --set human.cocontraction=1.5 2>&1; true")
set_tests_properties(cli_scenario_cocontraction_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "key 'human.cocontraction': expected a co-contraction level in \\[0, 1\\], got 1.5")
add_test(NAME cli_scenario_cocontraction_function_bad
         COMMAND sh -c "$<TARGET_FILE:exozero> scenario check ${PROJECT_SOURCE_DIR}/scenarios/paper_scenario1.yaml --set 'human.cocontraction=\"0.2*t\"' 2>&1; true")
set_tests_properties(cli_scenario_cocontraction_function_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "key 'human.cocontraction': expected a co-contraction level in \\[0, 1\\], got 1\\.000[0-9]* at t = 5\\.001 s")
add_test(NAME cli_scenario_motor_noise_deterministic
         COMMAND sh -c "run() { $<TARGET_FILE:exozero> run ${PROJECT_SOURCE_DIR}/scenarios/paper_scenario1.yaml --controller itsmc --duration 0.5 --json \"$@\" | grep -v wall_time; }; \
a=$(run --set human.motor_noise=0.05 --set 'human.cocontraction=\"0.5*step(t-0.2)\"') && b=$(run --set human.motor_noise=0.05 --set 'human.cocontraction=\"0.5*step(t-0.2)\"') && \
c=$(run --set human.motor_noise=0.05 --set 'human.cocontraction=\"0.5*step(t-0.2)\"' --set seed=2) && d=$(run) && \
[ \"$a\" = \"$b\" ] && [ \"$a\" != \"$c\" ] && [ \"$a\" != \"$d\" ] && echo same-seed-same-run")
set_tests_properties(cli_scenario_motor_noise_deterministic PROPERTIES PASS_REGULAR_EXPRESSION "same-seed-same-run")
# The `ideal` preset is a scenario subject like the others.
add_test(NAME cli_scenario_subject_ideal
         COMMAND exozero scenario check ${PROJECT_SOURCE_DIR}/scenarios/paper_scenario1.yaml --set subject=ideal)
set_tests_properties(cli_scenario_subject_ideal PROPERTIES PASS_REGULAR_EXPRESSION "ok \\(paper_scenario1.*subject ideal\\)")
# human.tendon: a value other than rigid | compliant is one error naming the key; a run with
# compliant tendons lists the key in its summary's scenario, a default run does not (its summary
# is the rigid tendon's of before, docs/models.md "Compliant tendons").
add_test(NAME cli_scenario_tendon_bad
         COMMAND sh -c "$<TARGET_FILE:exozero> scenario check ${PROJECT_SOURCE_DIR}/scenarios/paper_scenario1.yaml --set human.tendon=stiff 2>&1; true")
set_tests_properties(cli_scenario_tendon_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "key 'human.tendon': expected one of: rigid, compliant; got 'stiff'")
add_test(NAME cli_scenario_tendon_listed_when_set
         COMMAND sh -c "run() { $<TARGET_FILE:exozero> run ${PROJECT_SOURCE_DIR}/scenarios/paper_scenario1.yaml --controller itsmc --duration 0.05 --json \"$@\"; }; \
run --set human.tendon=compliant | grep -q '\"tendon\": \"compliant\"' && ! run | grep -q '\"tendon\"' && echo listed-only-when-set")
set_tests_properties(cli_scenario_tendon_listed_when_set PROPERTIES PASS_REGULAR_EXPRESSION "listed-only-when-set")
