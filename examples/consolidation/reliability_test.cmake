# ctest driver for the example's reliability paths (cmake -P). Variables: EXE (the example),
# SRC (examples/consolidation), WORK (a scratch directory), MODE:
#   restart   interrupted by SIGTERM at step 200 (the --raise-signal-at-step hook), restarted from
#             its checkpoint: every output file equals an uninterrupted run's byte for byte; a
#             truncated, a corrupted and another scenario's checkpoint are refused (exit 2).
#   blowup    a scenario that blows up, and a NaN injected at step 40 (--poison-at-step): exit 3,
#             the diagnostic names particle, field, time and step, the last good state is
#             written and restarts.
#   bad_input every file in bad_inputs/ exits with 2 and the message its "# expect:" line gives;
#             command-line mistakes exit with 2 and name the mistake; a run too large for the
#             memory is refused before anything is written; a thread count above the cores is
#             capped with a warning.
cmake_minimum_required(VERSION 3.25)

set(common ${SRC}/paper.toml --spacing 1.0 --end-time 0.6 --no-plots --threads 1 -q)

# Runs the example; checks the exit code and that stderr contains `expect` (if given).
function(run_example code expect)
  execute_process(COMMAND ${EXE} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc STREQUAL code)
    message(FATAL_ERROR "exit code ${rc}, expected ${code}: ${EXE} ${ARGN}\nstdout:\n${out}\nstderr:\n${err}")
  endif()
  if(NOT expect STREQUAL "")
    string(FIND "${err}" "${expect}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "stderr lacks '${expect}': ${EXE} ${ARGN}\nstderr:\n${err}")
    endif()
  endif()
  message(STATUS "exit ${rc} as expected: ${err}")
endfunction()

function(require_file f)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "missing: ${f}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

if(MODE STREQUAL "restart")
  run_example(0 "" ${common} -o ${WORK}/straight)
  # Periodic checkpoints as well: writing them must not perturb the run.
  run_example(4 "interrupted by SIGTERM" ${common} -o ${WORK}/restarted --checkpoint-interval 0.2
              --raise-signal-at-step 200)
  require_file(${WORK}/restarted/checkpoint.ckpt)
  file(COPY_FILE ${WORK}/restarted/checkpoint.ckpt ${WORK}/saved.ckpt)
  run_example(0 "" ${common} -o ${WORK}/restarted --checkpoint-interval 0.2 --restart ${WORK}/saved.ckpt)
  file(GLOB files RELATIVE ${WORK}/straight ${WORK}/straight/*)
  list(LENGTH files n)
  if(n LESS 10)
    message(FATAL_ERROR "only ${n} output files in ${WORK}/straight")
  endif()
  foreach(f IN LISTS files)
    if(f STREQUAL "summary.txt" OR f STREQUAL "scenario.toml")
      continue()
    endif()
    require_file(${WORK}/restarted/${f})
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/straight/${f} ${WORK}/restarted/${f}
                    RESULT_VARIABLE differ)
    if(differ)
      message(FATAL_ERROR "${f} differs between the straight and the restarted run")
    endif()
  endforeach()
  # summary.txt: equal but for the wall-clock time (every other line, worst_pressure_error_late
  # included, is compared).
  foreach(d straight restarted)
    file(STRINGS ${WORK}/${d}/summary.txt lines)
    list(FILTER lines EXCLUDE REGEX "^wall_s =")
    list(LENGTH lines kept)
    if(kept LESS 5)
      message(FATAL_ERROR "${WORK}/${d}/summary.txt has only ${kept} lines besides wall_s")
    endif()
    set(summary_${d} "${lines}")
  endforeach()
  if(NOT summary_straight STREQUAL summary_restarted)
    message(FATAL_ERROR "summary.txt differs:\n${summary_straight}\n${summary_restarted}")
  endif()
  message(STATUS "${n} output files identical after the restart")

  # Refused checkpoints: truncated, one byte changed, another scenario, not a checkpoint.
  file(SIZE ${WORK}/saved.ckpt size)
  execute_process(COMMAND head -c 4000 ${WORK}/saved.ckpt OUTPUT_FILE ${WORK}/truncated.ckpt)
  run_example(2 "truncated: the file has 4000 bytes" ${common} -o ${WORK}/bad --restart ${WORK}/truncated.ckpt)
  math(EXPR middle "${size} / 2")
  execute_process(COMMAND sh -c "cp '${WORK}/saved.ckpt' '${WORK}/flipped.ckpt' && printf 'Z' | dd of='${WORK}/flipped.ckpt' bs=1 seek=${middle} conv=notrunc status=none")
  run_example(2 "checksum mismatch" ${common} -o ${WORK}/bad --restart ${WORK}/flipped.ckpt)
  run_example(2 "numerics.end_time = 0.6 in the checkpoint, 0.5 in this run" ${SRC}/paper.toml --spacing 1.0
              --end-time 0.5 --no-plots --threads 1 -q -o ${WORK}/bad --restart ${WORK}/saved.ckpt)
  run_example(2 "not a sphmix checkpoint" ${common} -o ${WORK}/bad --restart ${SRC}/paper.toml)
elseif(MODE STREQUAL "blowup")
  run_example(3 "collapsed below 0.5 of its initial" ${SRC}/blowup.toml --no-plots --threads 1 -q -o ${WORK}/gravity)
  foreach(f last_good.ckpt last_good_soil.vtu last_good_water.vtu)
    require_file(${WORK}/gravity/${f})
  endforeach()
  run_example(3 "(step 40): water particle 7 (global id 15): density = nan is not finite" ${common}
              -o ${WORK}/poison --poison-at-step 40)
  # The state written is the good one before the poisoned step: it restarts and finishes.
  run_example(0 "" ${common} -o ${WORK}/poison --restart ${WORK}/poison/last_good.ckpt)
elseif(MODE STREQUAL "bad_input")
  file(GLOB cases ${SRC}/bad_inputs/*.toml)
  foreach(c IN LISTS cases)
    file(STRINGS ${c} first LIMIT_COUNT 1)
    string(REGEX REPLACE "^# expect: " "" expect "${first}")
    run_example(2 "${expect}" ${c} --no-plots -q -o ${WORK}/out)
  endforeach()
  run_example(2 "scenario file '${SRC}/no_such_file.toml' does not exist" ${SRC}/no_such_file.toml)
  run_example(2 "--spacing: '-1' is outside the allowed range (0, inf)" --spacing -1)
  # The command line's mistakes are named: not a number, an unknown option (with the nearest
  # known one, not "file does not exist" for its value), a second positional argument, an
  # output directory that cannot be created (before anything runs).
  run_example(2 "--spacing: 'abc' is not a number" --spacing abc)
  run_example(2 "--threads: '1.5' is not a whole number" --threads 1.5)
  run_example(2 "unknown option '--spacng' (did you mean '--spacing'?)" --spacng 0.5)
  run_example(2 "unexpected argument 'second.toml' (only one scenario file is taken)" ${SRC}/paper.toml second.toml)
  file(WRITE ${WORK}/a_file "not a directory\n")
  run_example(2 "command line (--output ${WORK}/a_file): output directory '${WORK}/a_file' cannot be used"
              ${SRC}/paper.toml -o ${WORK}/a_file)
  file(READ ${WORK}/a_file kept)
  if(NOT kept STREQUAL "not a directory\n")
    message(FATAL_ERROR "the refused output path ${WORK}/a_file was changed")
  endif()
  # A spacing whose run cannot fit in memory (8e8 particles a phase, an estimated 3.7 TiB) is
  # refused at once, before the particles are made, naming the spacing, the counts and the
  # estimate; an output directory holding an earlier run's files is left exactly as it was.
  file(MAKE_DIRECTORY ${WORK}/kept)
  file(WRITE ${WORK}/kept/history.csv "time_s\n0.5\n")
  file(WRITE ${WORK}/kept/scenario.toml "[geometry]\nspacing = 0.5\n")
  string(TIMESTAMP before "%s")
  run_example(2 "command line (--spacing 0.0005): geometry.spacing = 0.0005 needs an estimated"
              ${SRC}/paper.toml --spacing 0.0005 --no-plots -q -o ${WORK}/kept)
  string(TIMESTAMP after "%s")
  math(EXPR took "${after} - ${before}")
  if(took GREATER 10)
    message(FATAL_ERROR "the refusal of --spacing 0.0005 took ${took} s")
  endif()
  run_example(2 "800000000 soil + 800000000 water particles and 240016 + 240016 ghosts"
              ${SRC}/paper.toml --spacing 0.0005 --no-plots -q -o ${WORK}/kept)
  file(GLOB kept_files RELATIVE ${WORK}/kept ${WORK}/kept/*)
  file(READ ${WORK}/kept/history.csv kept_history)
  file(READ ${WORK}/kept/scenario.toml kept_scenario)
  if(NOT kept_files STREQUAL "history.csv;scenario.toml" OR NOT kept_history STREQUAL "time_s\n0.5\n"
     OR NOT kept_scenario STREQUAL "[geometry]\nspacing = 0.5\n")
    message(FATAL_ERROR "the refused run changed its output directory: ${kept_files}")
  endif()
  # Set in the scenario file, the message points at the line; a new output directory is not made.
  file(WRITE ${WORK}/huge.toml "[geometry]\nspacing = 0.0005\n")
  run_example(2 "huge.toml:2:11: geometry.spacing = 0.0005 needs an estimated" ${WORK}/huge.toml --no-plots -q
              -o ${WORK}/huge_out)
  if(EXISTS ${WORK}/huge_out)
    message(FATAL_ERROR "the refused run created its output directory ${WORK}/huge_out")
  endif()
  # A thread count above the cores (a typo, or a scenario from a bigger machine) is capped with a
  # warning that says where it was set, from the command line and from the scenario file; the
  # run goes on, on at most the process's cores.
  set(tiny --spacing 1.0 --no-plots --no-vtu -q)
  run_example(0 "command line (--threads 100000): numerics.threads = 100000 is above the" ${SRC}/paper.toml ${tiny}
              --end-time 0.02 --threads 100000 -o ${WORK}/threads_cli)
  file(WRITE ${WORK}/threads.toml "[numerics]\nthreads = 100000\nend_time = 0.02\n[output]\nprofile_times = [0.01]\n")
  run_example(0 "threads.toml:2:11: numerics.threads = 100000 is above the" ${WORK}/threads.toml ${tiny}
              -o ${WORK}/threads_file)
  # A conductivity below ten times what the pairwise implicit drag would leak at the drained
  # plate (DarcyDrag::leak_conductivity, 5.5e-4 m/s at the paper's spacing) is warned about,
  # with where it was set; the paper's own 0.01 m/s is not.
  file(WRITE ${WORK}/lowk.toml "[soil]\nconductivity = 1e-6\n[numerics]\nend_time = 0.02\n[output]\nprofile_times = [0.01]\n")
  run_example(0 "lowk.toml:2:16: soil.conductivity = 1e-06 m/s is below 10 times the" ${WORK}/lowk.toml
              --no-plots --no-vtu -q -o ${WORK}/lowk_out)
  execute_process(COMMAND ${EXE} ${SRC}/paper.toml --end-time 0.02 --no-plots --no-vtu -q -o ${WORK}/paper_k
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  string(FIND "${err}" "implicit drag would leak" at)
  if(NOT rc EQUAL 0 OR NOT at EQUAL -1)
    message(FATAL_ERROR "the paper's case (exit ${rc}) warned about its conductivity:\n${err}")
  endif()
else()
  message(FATAL_ERROR "unknown MODE '${MODE}'")
endif()
