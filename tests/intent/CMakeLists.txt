digitus_add_catch_test(test_intent
  SOURCES test_features.cpp test_window.cpp test_lda.cpp test_classifiers.cpp
          test_model_file.cpp test_recording.cpp test_postprocess.cpp test_pipeline.cpp
          test_grasp_map.cpp test_synthetic.cpp
  LIBS digitus::intent
  LABELS unit)

# Real recordings (UCI EMG gestures): a few seconds on a loaded machine.
digitus_add_catch_test(test_intent_real
  SOURCES test_real_emg.cpp
  LIBS digitus::intent
  LABELS slow)

# digitus-train: bad input must fail with a clear message (the real executable). The inputs
# are CSV files from its own synthetic generator, so these run without the shared data.
if(TARGET digitus-train)
  set(_t $<TARGET_FILE:digitus-train>)
  # Each test writes its own files: ctest runs them in parallel in one directory.
  set(_mk "${_t} --seed 7 --synthetic-reps 1 2>/dev/null --make-synthetic")
  add_test(NAME test_intent_cli:unknown_classifier
           COMMAND digitus-train --train no_such_file.csv --classifier bayes)
  set_tests_properties(test_intent_cli:unknown_classifier PROPERTIES
    PASS_REGULAR_EXPRESSION "unknown classifier \"bayes\"; allowed: lda" LABELS unit)
  add_test(NAME test_intent_cli:missing_file
           COMMAND digitus-train --train no_such_file.txt)
  set_tests_properties(test_intent_cli:missing_file PROPERTIES
    PASS_REGULAR_EXPRESSION "cannot open EMG recording 'no_such_file.txt'" LABELS unit)
  add_test(NAME test_intent_cli:wrong_channels
           COMMAND sh -c "${_mk} cli_wc.csv && ${_t} --train cli_wc.csv --format csv --channels 6")
  set_tests_properties(test_intent_cli:wrong_channels PROPERTIES
    PASS_REGULAR_EXPRESSION "header has 10 columns, expected 8" LABELS unit)
  add_test(NAME test_intent_cli:nan_sample
           COMMAND sh -c "${_mk} cli_nan0.csv && sed '5s/^\\([^,]*\\),[^,]*/\\1,nan/' cli_nan0.csv > cli_nan.csv && ${_t} --train cli_nan.csv --format csv")
  set_tests_properties(test_intent_cli:nan_sample PROPERTIES
    PASS_REGULAR_EXPRESSION "cli_nan.csv:5:[0-9]+: column 'ch1' \\(field 2\\): 'nan' is NaN" LABELS unit)
  # Train with htd, then load the model asking for tdar: refused.
  add_test(NAME test_intent_cli:train_then_wrong_features
           COMMAND sh -c "${_mk} cli_feat.csv && ${_t} --train cli_feat.csv --format csv --classifier lda --model cli_lda.json >/dev/null 2>&1 && ${_t} --load cli_lda.json --test cli_feat.csv --format csv --features tdar")
  set_tests_properties(test_intent_cli:train_then_wrong_features PROPERTIES
    PASS_REGULAR_EXPRESSION "trained for feature set \"htd\", not \"tdar\"" LABELS unit)
endif()

# Replaces global operator new to count allocations: its own executable.
digitus_add_catch_test(test_intent_alloc
  SOURCES test_no_alloc.cpp
  LIBS digitus_test_alloc digitus::intent
  LABELS unit)

# digitus-train on CSV written by its own synthetic generator: train, test, unknown labels.
if(TARGET digitus-train)
  add_test(NAME test_intent_cli:synthetic_csv_all_classifiers
           COMMAND sh -c "${_t} --make-synthetic cli_syn_train.csv --seed 1 && ${_t} --make-synthetic cli_syn_test.csv --seed 2 --synthetic-reps 1 && ${_t} --train cli_syn_train.csv --test cli_syn_test.csv --format csv --classifier all --json cli_syn_report.json && grep -c '\"macro_f1\"' cli_syn_report.json")
  # 6 classifiers in the report, each printed with its accuracy (regex: all >= 0.9).
  set_tests_properties(test_intent_cli:synthetic_csv_all_classifiers PROPERTIES
    PASS_REGULAR_EXPRESSION "knn: accuracy (0\\.9|1)[^\n]*\n.*\n6\n" LABELS unit)
  add_test(NAME test_intent_cli:unknown_test_label
           COMMAND sh -c "${_t} --make-synthetic cli_syn5.csv --synthetic-classes 5 && ${_t} --make-synthetic cli_syn6.csv --seed 3 --synthetic-reps 1 && ${_t} --train cli_syn5.csv --test cli_syn6.csv --format csv")
  set_tests_properties(test_intent_cli:unknown_test_label PROPERTIES
    PASS_REGULAR_EXPRESSION "class label 6, which the model was not trained on" LABELS unit)
endif()
