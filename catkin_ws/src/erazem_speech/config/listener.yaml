# listener (robot side, erazem_speech): /speech/audio -> pocketsphinx -> /speech/heard.
# Loaded as private parameters (~name) by launch/listener.launch (final_task.launch, speech:=audio).

# erazem_msgs/Audio in (16 kHz mono int16, one utterance a message), std_msgs/String out
audio_topic: /speech/audio
heard_topic: /speech/heard
# the robot's own sentences (std_msgs/String): a question sets the topic of the answers that follow
question_topic: /greeter/say
# recogniser: generic (pocketsphinx's English model, no grammar), grammar (JSGF sentences of the
# domain corpus), keywords (keyword spotting), domain_lm (bigram of the domain corpus backing off
# to every vocabulary word). domain_lm was chosen by bench/bench_speech.py (README: speech).
mode: domain_lm
# keywords mode: pocketsphinx's detection threshold per keyword (1e-3 measured best of 1e-1..1e-15)
keyword_threshold: 1.0e-3
# pocketsphinx's spectral noise removal (no difference measured at 10 and 20 dB)
remove_noise: false
# domain_lm: absolute discount of the bigram counts
lm_discount: 0.5
# drop recognised words whose posterior probability is below this (0: keep every word). Measured
# at 0.5: non-answers given a value 22 -> 14 of 72, but the sim's answers understood at 20 dB
# 0.95 -> 0.89 and new wordings 0.92 -> 0.71, so it is off.
min_word_posterior: 0.0
# domain_lm: decode each answer with a bigram of its question's topic (preferences, colour, yes/no;
# the robot's last question on question_topic), the whole-domain model before the first question.
# A topic model knows only its own answers and the non-answers: in the whole-domain model one
# woman's "yellow" was heard as "yeah nope" in every wording (bench/bench_speech.py, README).
topic_models: true
# confidence of a recognition (recogniser.answer_confidence: the least lattice posterior of the
# words that carry the value, capped by the mean posterior of all words; 0..1). At or above
# sure_confidence the words go to heard_topic and are taken; at or above unsure_confidence they
# go to unsure_topic (the brain confirms an unsure yes/no of the verdict or the marriage, and asks
# any other question again in other words); below, they are not passed on (an empty string, see
# publish_empty). Chosen by bench/bench_speech.py at 20 and 10 dB (docs/speech.md).
sure_confidence: 0.65
unsure_confidence: 0.3
# a second decode of each answer with the front end's vocal-tract length warped by this factor
# (pocketsphinx warp_type inverse_linear; 0: none). Where the two decodes hear different values
# the confidence is at most disagreement_confidence (unsure: confirmed or asked again). The high
# en-us+f3 voice's "red" is heard as "green" with sure posteriors: measured at 20 dB (bench_speech,
# every voice, seed 1), the sim's answers ending on a wrong value 2.3 % -> 1.1 %, for twice the
# decoding time (docs/speech.md).
second_opinion_warp: 1.3
disagreement_confidence: 0.5
# a voice whose median pitch (erazem_speech.pitch) is at or above this many Hz is decoded with the
# warped front end first and the plain one as the second opinion (0: the plain one always first).
# Men speak at about 85-155 Hz, women at 165-255: at 190 Hz the higher women's voices are warped
# (of the simulator's, f1, f2, f3, f5; f4 speaks at 180). Measured at 20 dB, seeds 1 and 2: the sim's
# answers ending on a wrong value 5 of 352 -> 1 of 352, first try right 0.78 -> 0.82 (docs/speech.md).
warp_above_hz: 190.0
unsure_topic: /speech/heard_unsure
# publish "" when nothing was recognised or its confidence is below unsure_confidence (the brain
# then asks again at once)
publish_empty: true
