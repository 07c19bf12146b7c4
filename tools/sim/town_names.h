// Word pools the generator draws names and character traits from.
#pragma once

#include <string>
#include <vector>

namespace ella::sim::names {

const std::vector<std::string>& FirstNames();
const std::vector<std::string>& LastNames();
const std::vector<std::string>& StreetNames();
const std::vector<std::string>& Occupations();
const std::vector<std::string>& Values();
const std::vector<std::string>& Hobbies();
const std::vector<std::string>& Lifestyles();
// Place name patterns per place type; "{}" is replaced by a word from PlaceWords().
const std::vector<std::string>& PlacePatterns(int place_type);
const std::vector<std::string>& PlaceWords();
const std::vector<std::string>& GroupNames();
const std::vector<std::string>& GroupPurposes();
struct CatalogueItem {
  std::string name;
  double price;
};
const std::vector<CatalogueItem>& Catalogue();
const std::vector<std::string>& ColourNames();

}  // namespace ella::sim::names
