# VSMA on TF-IDF vectors of the candidate phrases (word unigrams and bigrams), as in the paper.
defaults:
  - /schema/symbols/vsma/tfidf@_here_
  - _self_
