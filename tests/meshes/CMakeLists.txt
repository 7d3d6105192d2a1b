find_package(assimp REQUIRED)
find_package(nlohmann_json REQUIRED)
exozero_add_test(NAME test_meshes
                 SOURCES test_mass_properties.cpp test_mesh_import.cpp test_assets.cpp
                         test_gltf_export.cpp
                 LIBS exozero_meshes assimp::assimp nlohmann_json::nlohmann_json)

# The mesh-inertia command line: JSON on stdout, and a one-line error with exit status 1.
add_test(NAME MeshInertiaCli.PrintsJsonForABox
         COMMAND sh -c "f=$0; [ -f $f ] || { echo 'assimp-testmodels not installed'; exit 77; }; \
$<TARGET_FILE:exozero> mesh-inertia $f --mass 2 --json"
                 /usr/share/assimp/models/OBJ/box.obj)
set_tests_properties(MeshInertiaCli.PrintsJsonForABox PROPERTIES SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "^\\{\"com\":\\[0\\.0,0\\.0,0\\.0\\],\"inertia_com\":\\[\\[0\\.333333333333333[0-9]*,0\\.0,0\\.0\\].*\"mass\":2\\.0,.*\"volume\":1\\.0,\"watertight\":true\\}\n$")
add_test(NAME MeshInertiaCli.MissingFileIsOneLineAndExitStatus1
         COMMAND sh -c "out=$($<TARGET_FILE:exozero> mesh-inertia /nonexistent/link.stl 2>&1); rc=$?; \
[ $rc -eq 1 ] && [ $(printf '%s\\n' \"$out\" | wc -l) -eq 1 ] && echo \"rc=$rc $out\"")
set_tests_properties(MeshInertiaCli.MissingFileIsOneLineAndExitStatus1 PROPERTIES
  PASS_REGULAR_EXPRESSION "^rc=1 exozero: error: /nonexistent/link.stl: no such mesh file\n$")
add_test(NAME MeshGenCli.WritesAssetsThatMeshInertiaAccepts
         COMMAND sh -c "d=$(mktemp -d) && $<TARGET_FILE:exozero> mesh-gen --out $d/a --upper-arm 0.30 >/dev/null && \
$<TARGET_FILE:exozero> mesh-inertia $d/a/human_upper_arm.stl --density 1060 --json; rc=$?; rm -rf $d; exit $rc")
set_tests_properties(MeshGenCli.WritesAssetsThatMeshInertiaAccepts PROPERTIES
  PASS_REGULAR_EXPRESSION "\"com\":\\[[^,]+,-0\\.15[0-9]*,.*\"watertight\":true")
